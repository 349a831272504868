#include "weaver/stack/vio_feed.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "weaver/stack/stack_config.h"
#include "weaver/vio/vio_types.h"

namespace weaver::stack {
namespace {

// The robot stands still (the IMU says so), with blank camera frames; after the restart
// interval its legs claim a walk far beyond the window's divergence speed: the window, on the
// IMU and the legs alone, diverges. The feed restarts it from the navigation pose without
// moving that pose, keeps the counters, and a second divergence within vio.restart_interval of
// the restart leaves the odometry lost.
class VioFeedRestartTest : public ::testing::Test {
 protected:
  static constexpr double kDt = 0.01;  // control tick and IMU period [s]

  VioFeedRestartTest()
      : model_(StackConfig{}.robot, model::CameraConfig{}),
        pixels_(static_cast<std::size_t>(model_.camera_intrinsics().width *
                                         model_.camera_intrinsics().height * 3),
                0) {}

  // Runs until `until` [s], the legs at `leg_speed` forward [m/s]; returns the largest step of
  // the navigation pose between two ticks [m].
  double RunUntil(VioFeed& feed, double until, double leg_speed) {
    double largest_step = 0.0;
    for (; t_ < until - 1e-9; t_ += kDt) {
      Measurements m;
      m.t = t_;
      m.imu.stamp = t_;
      m.imu.period = kDt;
      m.imu.count = ++imu_count_;
      m.imu.f_I = Vec3(0.0, 0.0, kGravity);
      leg_pose_.p_WB.x() += leg_speed * kDt;
      leg_pose_.stamp = t_;
      const estimation::PoseEstimate nav = feed.Tick(m, leg_pose_, true, kDt);
      if (t_ > kDt) largest_step = std::max(largest_step, (nav.p_WB - last_nav_).norm());
      last_nav_ = nav.p_WB;
      if (++tick_ % 20 == 0) {  // 5 Hz camera
        StereoFrame frame;
        frame.left = frame.right = pixels_.data();
        frame.width = model_.camera_intrinsics().width;
        frame.height = model_.camera_intrinsics().height;
        frame.stamp = t_;
        feed.Frame(frame, leg_pose_);
      }
    }
    return largest_step;
  }

  model::RobotModel model_;
  std::vector<std::uint8_t> pixels_;
  estimation::PoseEstimate leg_pose_{Vec3(0.0, 0.0, 0.2), 0.0, 0.0, 0.0, 0.0, true};
  Vec3 last_nav_ = Vec3::Zero();
  double t_ = 0.0;
  std::uint64_t imu_count_ = 0;
  int tick_ = 0;
};

TEST_F(VioFeedRestartTest, ADivergedWindowStartsAgainOnceWithinTheInterval) {
  vio::VioConfig config;
  config.restart_interval = 10.0;
  VioFeed feed(config, model_);
  feed.Start(leg_pose_);
  RunUntil(feed, config.restart_interval + 1.0, 0.0);
  ASSERT_EQ(feed.counters().diverged, 0u);
  const double speed = 2.0 * config.estimator.max_speed;
  double step = 0.0;
  while (feed.counters().diverged == 0 && t_ < config.restart_interval + 10.0)
    step = std::max(step, RunUntil(feed, t_ + 0.2, speed));
  ASSERT_EQ(feed.counters().diverged, 1u) << "the legs' walk should make the window diverge";
  EXPECT_EQ(feed.counters().restarts, 1u);
  EXPECT_NE(feed.health(t_), vio::VioHealth::kLost);
  EXPECT_GE(feed.counters().frames, 55u);  // counters carried through the restart
  // Within the interval, a second divergence is final.
  step = std::max(step, RunUntil(feed, t_ + 5.0, speed));
  EXPECT_EQ(feed.counters().restarts, 1u);
  EXPECT_GE(feed.counters().diverged, 2u);
  EXPECT_EQ(feed.health(t_), vio::VioHealth::kLost);
  // The pose the path follower sees never jumped: it moves with the legs (0.1 m per tick) and
  // the anchor's glide, whatever the window did.
  EXPECT_LT(step, 1.5 * speed * kDt);
}

TEST_F(VioFeedRestartTest, WithoutRestartsADivergenceIsLost) {
  vio::VioConfig config;
  config.restart_interval = 0.0;
  VioFeed feed(config, model_);
  feed.Start(leg_pose_);
  RunUntil(feed, 5.0, 2.0 * config.estimator.max_speed);
  ASSERT_GE(feed.counters().diverged, 1u);
  EXPECT_EQ(feed.counters().restarts, 0u);
  EXPECT_EQ(feed.health(t_), vio::VioHealth::kLost);
}

}  // namespace
}  // namespace weaver::stack
