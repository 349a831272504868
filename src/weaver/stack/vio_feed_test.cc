#include "weaver/stack/vio_feed.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "weaver/common/angles.h"
#include "weaver/stack/stack_config.h"
#include "weaver/vio/vio_types.h"

namespace weaver::stack {
namespace {

// A robot that stands (the IMU feels gravity only, unless told to turn) in front of blank camera
// frames at 5 Hz, its legs claiming whatever speed a test asks for, driven through a VioFeed.
struct StandingRobot {
  static constexpr double kDt = 0.01;  // control tick and IMU period [s]

  StandingRobot()
      : robot_model(StackConfig{}.robot, model::CameraConfig{}),
        pixels(static_cast<std::size_t>(robot_model.camera_intrinsics().width *
                                        robot_model.camera_intrinsics().height * 3),
               0) {}

  // A feed over this robot's model, started at its pose.
  std::unique_ptr<VioFeed> StartFeed(const vio::VioConfig& config) const {
    auto feed = std::make_unique<VioFeed>(config, robot_model);
    feed->Start(leg_pose);
    return feed;
  }

  // Runs until `until` [s], the legs at `leg_speed` forward [m/s]; returns the largest step of
  // the navigation pose between two ticks [m].
  double RunUntil(VioFeed& feed, double until, double leg_speed) {
    double largest_step = 0.0;
    for (; now < until - 1e-9; now += kDt) {
      Measurements m;
      m.t = now;
      m.imu.stamp = now;
      m.imu.period = imu_period;
      m.imu.count = ++imu_count;
      m.imu.f_I = Vec3(0.0, 0.0, kGravity) + accel_bias;
      // The sample is the mean rate over (t - kDt, t]: the yaw rate while it lies in the turn.
      const bool turning = now > kTurnStart + 1e-9 && now < kTurnEnd + 1e-9;
      m.imu.omega_I = Vec3(0.0, 0.0, turning ? yaw_rate : 0.0);
      leg_pose.yaw = yaw_rate * std::clamp(now - kTurnStart, 0.0, kTurnEnd - kTurnStart);
      leg_pose.p_WB.x() += leg_speed * kDt;
      leg_pose.stamp = now;
      // The share of the weight on the stance feet: `carried`, or alternating between it and
      // `carried_alternate` from tick to tick when that is set.
      const double share = carried_alternate >= 0.0 && ticks % 2 == 1 ? carried_alternate : carried;
      const estimation::PoseEstimate nav = feed.Tick(m, leg_pose, true, share, kDt);
      if (now > kDt) largest_step = std::max(largest_step, (nav.p_WB - last_nav).norm());
      last_nav = nav.p_WB;
      if (++ticks % 20 == 0 && camera == Camera::kBlindFrames) {
        feed.BlindFrame(now, leg_pose);
      } else if (ticks % 20 == 0 && camera == Camera::kBlank) {  // 5 Hz camera
        StereoFrame frame;
        frame.left = frame.right = pixels.data();
        frame.width = robot_model.camera_intrinsics().width;
        frame.height = robot_model.camera_intrinsics().height;
        frame.stamp = now;
        feed.Frame(frame, leg_pose);
        frame_yaw_error.push_back(
            ToRollPitchYaw(feed.odometry_state().q_WB.toRotationMatrix()).yaw - leg_pose.yaw);
      }
    }
    return largest_step;
  }

  // What reaches the feed every fifth of a second: a blank pair, a blind frame period (a frozen
  // or unusable camera, VioFeed::BlindFrame), or nothing.
  enum class Camera { kBlank, kBlindFrames, kNone };
  Camera camera = Camera::kBlank;
  Vec3 accel_bias = Vec3::Zero();            // added to the accelerometer [m/s^2]
  static constexpr double kTurnStart = 0.2;  // [s]
  static constexpr double kTurnEnd = 0.7;    // [s]
  double yaw_rate = 0.0;                     // during the turn [rad/s]
  double imu_period = kDt;                   // Measurements::imu.period
  double carried = 1.0;                      // share of the weight on the stance feet
  double carried_alternate = -1.0;           // every other tick's share (< 0: none)
  std::vector<double> frame_yaw_error;       // odometry yaw - true yaw at each frame [rad]
  model::RobotModel robot_model;
  std::vector<std::uint8_t> pixels;
  estimation::PoseEstimate leg_pose{Vec3(0.0, 0.0, 0.2), 0.0, 0.0, 0.0, 0.0, true};
  Vec3 last_nav = Vec3::Zero();
  double now = 0.0;
  std::uint64_t imu_count = 0;
  int ticks = 0;
};

// After the restart interval the standing robot's legs claim a walk far beyond the window's
// divergence speed: the window, on the IMU and the legs alone, diverges. The feed restarts it
// from the navigation pose without moving that pose, keeps the counters, and a second
// divergence within vio.restart_interval of the restart leaves the odometry lost.
TEST(VioFeedTest, ADivergedWindowStartsAgainOnceWithinTheInterval) {
  StandingRobot robot;
  vio::VioConfig config;
  config.restart_interval = 10.0;
  const std::unique_ptr<VioFeed> started = robot.StartFeed(config);
  VioFeed& feed = *started;
  robot.RunUntil(feed, config.restart_interval + 1.0, 0.0);
  ASSERT_EQ(feed.counters().diverged, 0u);
  const double speed = 2.0 * config.estimator.max_speed;
  double step = 0.0;
  while (feed.counters().diverged == 0 && robot.now < config.restart_interval + 10.0)
    step = std::max(step, robot.RunUntil(feed, robot.now + 0.2, speed));
  ASSERT_EQ(feed.counters().diverged, 1u) << "the legs' walk should make the window diverge";
  EXPECT_EQ(feed.counters().restarts, 1u);
  EXPECT_NE(feed.health(robot.now), vio::VioHealth::kLost);
  EXPECT_GE(feed.counters().frames, 55u);  // counters carried through the restart
  // Within the interval, a second divergence is final.
  step = std::max(step, robot.RunUntil(feed, robot.now + 5.0, speed));
  EXPECT_EQ(feed.counters().restarts, 1u);
  EXPECT_GE(feed.counters().diverged, 2u);
  EXPECT_EQ(feed.health(robot.now), vio::VioHealth::kLost);
  // The pose the path follower sees never jumped: it moves with the legs (0.1 m per tick) and
  // the anchor's glide, whatever the window did.
  EXPECT_LT(step, 1.5 * speed * StandingRobot::kDt);
}

// A standing robot whose camera gives 10 s without a usable pair, while its accelerometer
// starts to read 0.05 m/s^2 forward that the window has not learned. Fed a blind frame period
// every fifth of a second, the window keeps taking keyframes on the IMU and the legs (which say:
// standing) and stays put; fed nothing, it bridges the 10 s on the IMU alone when frames come
// back, and the bias carries it away (up to 0.5 * 0.05 * 10^2 = 2.5 m).
TEST(VioFeedTest, BlindFramePeriodsKeepTheWindowOffTheImuAlone) {
  double moved[2] = {0.0, 0.0};
  for (const StandingRobot::Camera gap :
       {StandingRobot::Camera::kBlindFrames, StandingRobot::Camera::kNone}) {
    StandingRobot robot;
    const std::unique_ptr<VioFeed> started = robot.StartFeed(vio::VioConfig{});
    VioFeed& feed = *started;
    robot.RunUntil(feed, 2.0, 0.0);
    const Vec3 before = feed.odometry_state().p_WB;
    const std::uint64_t frames = feed.counters().frames;
    robot.camera = gap;
    robot.accel_bias = Vec3(0.05, 0.0, 0.0);
    robot.RunUntil(feed, 12.0, 0.0);
    robot.camera = StandingRobot::Camera::kBlank;
    robot.RunUntil(feed, 12.5, 0.0);
    moved[gap == StandingRobot::Camera::kNone] = (feed.odometry_state().p_WB - before).norm();
    if (gap == StandingRobot::Camera::kBlindFrames) {
      EXPECT_GE(feed.counters().frames, frames + 50u);  // one keyframe per frame period
      EXPECT_GE(feed.counters().blind_frames, 50u);
    }
  }
  std::printf("[ vio ] after a 10 s gap: %.3f m with blind frame periods, %.3f m without frames\n",
              moved[0], moved[1]);
  EXPECT_LT(moved[0], 0.05) << "blind frame periods";
  EXPECT_GT(moved[1], 0.5) << "nothing for 10 s";
}

// A turn of 1 rad/s from 0.2 to 0.7 s, standing, blind: the frames at 0.39 and 0.59 s fall
// inside it. Each sample is the mean over the period that ends at its stamp, so the feed hands
// it on as holding from the period's start, and the window's yaw is the turn's at every frame.
// Read as holding from its stamp on (period 0), the window turns one sample late.
TEST(VioFeedTest, AnImuSampleHoldsOverThePeriodItWasAveragedOver) {
  for (const double period : {StandingRobot::kDt, 0.0}) {
    StandingRobot run;
    run.yaw_rate = 1.0;
    run.imu_period = period;
    run.RunUntil(*run.StartFeed(vio::VioConfig{}), 1.2, 0.0);
    ASSERT_GE(run.frame_yaw_error.size(), 5u);
    double worst = 0.0;
    for (const double e : run.frame_yaw_error) worst = std::max(worst, std::abs(e));
    std::printf("period %.3f s: largest yaw error at a frame %.5f rad\n", period, worst);
    if (period > 0.0) {
      EXPECT_LT(worst, 1e-3);
    } else {
      EXPECT_NEAR(worst, 1.0 * StandingRobot::kDt, 3e-3);  // one sample of the turn
    }
  }
}

// The standing robot's legs start claiming 0.5 m/s one tick after a frame (feet sliding under a
// body that stays put). Until the next frame the navigation pose moves with the window's
// velocity at its fix, carried on by the IMU (vio.between_frames: imu): it stays. With the
// legs between frames it runs 0.5 m/s ahead at once. Without any frame (no fix to carry), the
// legs carry it in either case.
TEST(VioFeedTest, BetweenFramesTheWindowsVelocityCarriesThePoseNotTheLegs) {
  for (const vio::BetweenFrames between : {vio::BetweenFrames::kImu, vio::BetweenFrames::kLegs}) {
    for (const StandingRobot::Camera camera :
         {StandingRobot::Camera::kBlank, StandingRobot::Camera::kNone}) {
      StandingRobot robot;
      robot.camera = camera;
      vio::VioConfig config;
      config.between_frames = between;
      const std::unique_ptr<VioFeed> feed = robot.StartFeed(config);
      robot.RunUntil(*feed, 3.01, 0.0);  // the frame of 3.00 s was the last one
      const Vec3 before = robot.last_nav;
      robot.RunUntil(*feed, 3.17, 0.5);  // 0.16 s, no frame
      const double moved = (robot.last_nav - before).norm();
      std::printf("[ vio ] between frames: %s, %s: moved %.4f m\n",
                  vio::kBetweenFramesNames[static_cast<int>(between)],
                  camera == StandingRobot::Camera::kBlank ? "frames" : "no frames", moved);
      if (between == vio::BetweenFrames::kImu && camera == StandingRobot::Camera::kBlank) {
        EXPECT_LT(moved, 0.005);
      } else {
        EXPECT_NEAR(moved, 0.5 * 0.16, 0.006);
      }
    }
  }
}

TEST(VioFeedTest, WithoutRestartsADivergenceIsLost) {
  StandingRobot robot;
  vio::VioConfig config;
  config.restart_interval = 0.0;
  const std::unique_ptr<VioFeed> started = robot.StartFeed(config);
  VioFeed& feed = *started;
  robot.RunUntil(feed, 5.0, 2.0 * config.estimator.max_speed);
  ASSERT_GE(feed.counters().diverged, 1u);
  EXPECT_EQ(feed.counters().restarts, 0u);
  EXPECT_EQ(feed.health(robot.now), vio::VioHealth::kLost);
}

// The legs' velocity is a measurement only over periods in which the loaded stance feet
// carried vio.leg_min_support of the weight on average: on the grass course, periods below half
// the weight read the body 0.04-0.22 m/s faster than it went (docs/vio.md, "The legs' weight
// on the ground").
TEST(VioFeedTest, LegsThatCarryLittleOfTheWeightGiveNoVelocity) {
  StandingRobot robot;
  const vio::VioConfig config = StackConfig{}.vio;
  ASSERT_DOUBLE_EQ(config.leg_min_support, 0.5);
  auto feed = robot.StartFeed(config);
  robot.RunUntil(*feed, 2.0, 0.0);  // 10 frames, the whole weight on the feet
  const std::uint64_t carried = feed->leg_velocities_queued();
  EXPECT_GE(carried, 9u);
  EXPECT_EQ(feed->leg_velocities_unsupported(), 0u);
  robot.carried = 0.3;  // 10 frames on feet that carry 30 % of the weight
  robot.RunUntil(*feed, 4.0, 0.0);
  EXPECT_EQ(feed->leg_velocities_queued(), carried);
  EXPECT_EQ(feed->leg_velocities_unsupported(), 10u);
  robot.carried_alternate = 0.8;  // 30 and 80 % from tick to tick: 55 % over each period
  robot.RunUntil(*feed, 6.0, 0.0);
  EXPECT_EQ(feed->leg_velocities_queued(), carried + 10u);
  EXPECT_EQ(feed->leg_velocities_unsupported(), 10u);
  EXPECT_EQ(feed->counters().leg_factor_frames, feed->leg_velocities_queued());
}

}  // namespace
}  // namespace weaver::stack
