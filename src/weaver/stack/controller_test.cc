#include "weaver/stack/controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "weaver/common/angles.h"
#include "weaver/estimation/leg_state.h"
#include "weaver/kinematics/leg_kinematics.h"
#include "weaver/vio/vio_types.h"

// Counts heap allocations of this test binary, to check that Update() allocates nothing.
// The replacement pair is malloc/free based on purpose; GCC cannot see that both are replaced.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace weaver::stack {
namespace {

constexpr double kDt = 0.01;  // 100 Hz control tick

/// A kinematic stand-in for the robot: servos track the goals exactly, the body moves with
/// the executed twist (reported as the external pose). Enough to exercise the whole tick
/// without physics.
struct KinematicRobot {
  Measurements m;
  double yaw = 0.0;
  /// With a model: the joint torques hold this load [N] along B's z on every foot the
  /// controller holds in stance (tau = -J_v^T F, estimation/leg_state.h), 0 on the others.
  const model::RobotModel* model = nullptr;
  double stance_load = 0.0;
  void Advance(const Controller& c) {
    const gait::BodyTwist& tw = c.data().twist;
    Vec3& p = m.external_pose.p_WB;
    p.x() += kDt * (std::cos(yaw) * tw.v_x - std::sin(yaw) * tw.v_y);
    p.y() += kDt * (std::sin(yaw) * tw.v_x + std::cos(yaw) * tw.v_y);
    yaw += kDt * tw.yaw_rate;
    m.external_pose.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
    m.joints.q = c.commands().q_goal;
    if (model != nullptr) LoadStanceFeet(c);
    m.t += kDt;
    m.imu.stamp = m.t;
    m.joints.stamp = {m.t, m.t};
    m.external_pose.stamp = m.t;
  }
  void LoadStanceFeet(const Controller& c) {
    m.joints.tau.fill(0.0);
    for (LegId leg : kAllLegs) {
      if (!c.data().stance[leg]) continue;
      const Vec5 q = estimation::LegJoints(m.joints.q, leg);
      Vec3 p_LF;
      const Mat65 J_L = kinematics::FootJacobian(model->leg_geometry(), q, &p_LF);
      const Vec3 F_L = model->X_BL(leg).linear().transpose() * Vec3(0.0, 0.0, stance_load);
      const Vec5 tau = -J_L.topRows<3>().transpose() * F_L;
      for (int j = 0; j < kJointsPerLeg; ++j) {
        m.joints.tau[static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)))] = tau[j];
      }
    }
  }
};

/// A textured stereo pair with a constant disparity (a fronto-parallel plane).
struct SyntheticPair {
  std::vector<std::uint8_t> left, right;
  StereoFrame frame;
  SyntheticPair(int width, int height, int disparity) {
    left.resize(static_cast<std::size_t>(width * height * 3));
    right.resize(left.size());
    std::uint32_t state = 12345;
    for (auto& px : left) {
      state = state * 1664525u + 1013904223u;
      px = static_cast<std::uint8_t>(state >> 24);
    }
    for (int v = 0; v < height; ++v) {
      for (int u = 0; u < width; ++u) {
        const int src = std::min(width - 1, u + disparity);
        for (int ch = 0; ch < 3; ++ch) {
          right[static_cast<std::size_t>((v * width + u) * 3 + ch)] =
              left[static_cast<std::size_t>((v * width + src) * 3 + ch)];
        }
      }
    }
    frame.left = left.data();
    frame.right = right.data();
    frame.width = width;
    frame.height = height;
    frame.channels = 3;
  }
};

class ControllerTest : public ::testing::Test {
 protected:
  ControllerTest() : model_(model::RobotConfig{}) {
    config_.adaptation.mode = adaptation::AdaptationMode::kNonAdaptive;
    // The kinematic robot reports its pose; the odometries have tests of their own below.
    config_.controller.odometry = estimation::OdometrySource::kGroundTruth;
    robot_.m.external_pose.available = true;
    robot_.m.external_pose.p_WB = Vec3(0.5, 0.0, 0.22);
    robot_.m.imu.stamp = 0.0;  // fresh samples at t = 0
    robot_.m.joints.stamp = {0.0, 0.0};
  }
  /// A controller on the path (0, 0)-(3, 0) starting at `robot`'s external pose, with
  /// `robot`'s joints at its standing goals.
  std::unique_ptr<Controller> OnPathAt(KinematicRobot& robot) {
    auto c = std::make_unique<Controller>(config_, model_);
    c->SetPath({{0.0, 0.0}, {3.0, 0.0}});
    estimation::PoseEstimate start;
    start.p_WB = robot.m.external_pose.p_WB;
    start.valid = true;
    c->SetInitialPose(start);
    robot.m.joints.q = c->standing_goals();
    return c;
  }

  StackConfig config_;
  model::RobotModel model_;
  KinematicRobot robot_;
};

TEST_F(ControllerTest, StandsStillBeforeStartup) {
  Controller c(config_, model_);
  c.SetPath({{0.0, 0.0}, {5.0, 0.0}});
  robot_.m.joints.q = c.standing_goals();
  EXPECT_EQ(c.Update(robot_.m, kDt), ControllerStatus::kOk);
  const auto goals = c.commands().q_goal;
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_NEAR(goals[static_cast<std::size_t>(i)], c.standing_goals()[static_cast<std::size_t>(i)],
                1e-6)
        << i;
  }
  EXPECT_FALSE(c.data().walking);
  EXPECT_EQ(c.faults().ik_out_of_reach, 0u);
}

// Navigating on the visual-inertial odometry the robot stands vio.stand_time first (the
// window learns the gyro's bias at rest); on any other pose source, and with the odometry only
// beside the truth (the walk is the ground-truth one), controller.startup_time.
TEST(StackConfigTest, TheRobotStandsForTheOdometryOnlyWhenItNavigatesOnIt) {
  StackConfig c;
  ASSERT_EQ(c.controller.odometry, estimation::OdometrySource::kVio);
  EXPECT_DOUBLE_EQ(c.stand_time(), c.vio.stand_time);
  EXPECT_GT(c.vio.stand_time, c.controller.startup_time);
  c.controller.startup_time = c.vio.stand_time + 2.0;  // the longer of the two
  EXPECT_DOUBLE_EQ(c.stand_time(), c.vio.stand_time + 2.0);
  c.controller.startup_time = 1.0;
  c.controller.vio_beside_truth = true;
  EXPECT_DOUBLE_EQ(c.stand_time(), 1.0);
  c.controller.vio_beside_truth = false;
  for (const auto source :
       {estimation::OdometrySource::kGroundTruth, estimation::OdometrySource::kLegInertial}) {
    c.controller.odometry = source;
    EXPECT_DOUBLE_EQ(c.stand_time(), 1.0);
  }
}

TEST_F(ControllerTest, NonFiniteMeasurementIsRejectedAndGoalsHeld) {
  Controller c(config_, model_);
  c.SetPath({{0.0, 0.0}, {5.0, 0.0}});
  robot_.m.joints.q = c.standing_goals();
  c.Update(robot_.m, kDt);
  const auto before = c.commands().q_goal;
  Measurements bad = robot_.m;
  bad.joints.q[7] = std::nan("");
  EXPECT_EQ(c.Update(bad, kDt), ControllerStatus::kRejected);
  const auto after = c.commands().q_goal;
  EXPECT_EQ(c.faults().nan_rejected, 1u);
  EXPECT_EQ(before, after);
}

TEST_F(ControllerTest, StaleJointDataIsCounted) {
  Controller c(config_, model_);
  c.SetPath({{0.0, 0.0}, {5.0, 0.0}});
  robot_.m.joints.q = c.standing_goals();
  robot_.m.t = 1.0;
  robot_.m.imu.stamp = 1.0;
  robot_.m.joints.stamp = {0.5, 1.0};  // one bus lagging is enough
  // Counted, and a bus that old is lost: the safe stop begins.
  EXPECT_EQ(c.Update(robot_.m, kDt), ControllerStatus::kStopping);
  EXPECT_EQ(c.faults().stale_joints, 1u);
  EXPECT_EQ(c.faults().stale_imu, 0u);
  EXPECT_EQ(c.supervisor().stop_reason(), Detection::kBusLost);
}

TEST_F(ControllerTest, WithoutAnyPoseSourceTheRobotStands) {
  // Navigation on the external pose alone (the ground-truth ablation), and none arrives.
  config_.controller.odometry = estimation::OdometrySource::kGroundTruth;
  Controller c(config_, model_);
  c.SetPath({{0.0, 0.0}, {5.0, 0.0}});
  robot_.m.joints.q = c.standing_goals();
  robot_.m.external_pose.available = false;
  robot_.m.t = 2.0;  // past startup, with fresh sensors
  robot_.m.imu.stamp = 2.0;
  robot_.m.joints.stamp = {2.0, 2.0};
  EXPECT_EQ(c.Update(robot_.m, kDt), ControllerStatus::kDegraded);
  EXPECT_EQ(c.faults().invalid_pose, 1u);
  EXPECT_FALSE(c.data().walking);
}

TEST_F(ControllerTest, WalksAlongThePathWithAtLeastThreeFeetDown) {
  Controller c(config_, model_);
  c.SetPath({{0.0, 0.0}, {3.0, 0.0}});
  robot_.m.joints.q = c.standing_goals();
  int min_stance = kNumLegs;
  for (int i = 0; i < 1500; ++i) {
    c.Update(robot_.m, kDt);
    if (c.data().walking) min_stance = std::min(min_stance, c.data().num_stance);
    robot_.Advance(c);
  }
  EXPECT_GE(min_stance, 3);
  const Vec3& p = robot_.m.external_pose.p_WB;
  EXPECT_GT(p.x(), 1.5);  // 15 s at the non-adaptive stride rate
  EXPECT_NEAR(p.y(), 0.0, 0.05);
  EXPECT_EQ(c.faults().ik_out_of_reach, 0u);
}

TEST_F(ControllerTest, NesmIsComputedEveryTickAndSlowsTheWalkWhenLow) {
  // Walking on flat ground, the margin of the support feet is positive and above the default
  // bound, so the speed is untouched; with a bound above any reachable margin, every step after
  // the first is walked at the lowest speed factor and counted.
  auto walk = [&](double bound, double* max_scale_walking, double* min_nesm) {
    StackConfig cfg = config_;
    cfg.controller.nesm_slow_below = bound;
    Controller c(cfg, model_);
    c.SetPath({{0.0, 0.0}, {3.0, 0.0}});
    KinematicRobot robot = robot_;
    robot.m.joints.q = c.standing_goals();
    *max_scale_walking = 0.0;
    *min_nesm = 1.0;
    for (int i = 0; i < 800; ++i) {
      c.Update(robot.m, kDt);
      if (c.data().t > 3.0) {
        *max_scale_walking = std::max(*max_scale_walking, c.data().speed_scale);
        *min_nesm = std::min(*min_nesm, c.data().nesm);
      }
      robot.Advance(c);
    }
    return c.faults().nesm_slowdown;
  };
  double scale = 0.0, nesm = 0.0;
  EXPECT_EQ(walk(config_.controller.nesm_slow_below, &scale, &nesm), 0u);
  EXPECT_DOUBLE_EQ(scale, 1.0);
  EXPECT_GT(nesm, config_.controller.nesm_slow_below);
  EXPECT_GT(walk(1.0, &scale, &nesm), 400u);
  EXPECT_DOUBLE_EQ(scale, config_.controller.nesm_min_speed_scale);
}

TEST_F(ControllerTest, LegInertialOdometryIsOwnedByTheController) {
  // The controller navigates on its own estimate: with the external pose frozen at the start,
  // the leg-inertial pose still advances along the path as the feet push the body.
  config_.controller.odometry = estimation::OdometrySource::kLegInertial;
  robot_.model = &model_;
  robot_.stance_load = 30.0;  // a tripod carrying the robot's weight
  const Vec3 start = robot_.m.external_pose.p_WB;
  const std::unique_ptr<Controller> controller = OnPathAt(robot_);
  Controller& c = *controller;
  for (int i = 0; i < 600; ++i) {
    c.Update(robot_.m, kDt);
    robot_.Advance(c);
    robot_.m.external_pose.p_WB = start;  // a wrong external pose must not matter
  }
  EXPECT_TRUE(c.data().pose.valid);
  EXPECT_GT(c.data().pose.p_WB.x(), start.x() + 0.3);
  EXPECT_NEAR(c.data().pose.p_WB.y(), 0.0, 0.05);
}

TEST_F(ControllerTest, OnlyLoadedStanceFeetCarryTheLegOdometry) {
  // The servos report no load on any foot (the feet hang in the air): the gait still walks
  // them through stance, but no foot is on the ground, so the leg-inertial pose stays put;
  // with controller.stance_load_min 0 the schedule alone moves it.
  config_.controller.odometry = estimation::OdometrySource::kLegInertial;
  auto walk = [this](double load_min, double load) {
    config_.controller.stance_load_min = load_min;
    KinematicRobot robot = robot_;
    robot.model = &model_;
    robot.stance_load = load;
    const double start_x = robot.m.external_pose.p_WB.x();
    const std::unique_ptr<Controller> controller = OnPathAt(robot);
    Controller& c = *controller;
    int contact_ticks = 0;
    for (int i = 0; i < 600; ++i) {
      c.Update(robot.m, kDt);
      robot.Advance(c);
      for (LegId leg : kAllLegs) contact_ticks += c.data().contact[leg];
    }
    return std::pair{c.data().pose.p_WB.x() - start_x, contact_ticks};
  };
  const auto [unloaded_dx, unloaded_contacts] = walk(8.0, 0.0);
  EXPECT_EQ(unloaded_contacts, 0);
  EXPECT_NEAR(unloaded_dx, 0.0, 1e-9);
  const auto [schedule_dx, schedule_contacts] = walk(0.0, 0.0);
  EXPECT_GT(schedule_contacts, 1800);  // at least three feet on every tick
  EXPECT_GT(schedule_dx, 0.3);
  // A load just under the bound is no contact, just over it is (the law is along gravity: the
  // IMU is level here, so along B's z).
  EXPECT_EQ(walk(8.0, 7.9).second, 0);
  const auto [loaded_dx, loaded_contacts] = walk(8.0, 8.1);
  EXPECT_EQ(loaded_contacts, schedule_contacts);
  EXPECT_NEAR(loaded_dx, schedule_dx, 0.01);  // the loads move the impedance law's goals a little
}

TEST_F(ControllerTest, StereoFrameOfTheWrongSizeIsRejected) {
  Controller c(config_, model_);
  SyntheticPair pair(64, 48, 8);
  c.ProcessStereoFrame(pair.frame);
  EXPECT_EQ(c.faults().stereo_frames, 1u);
  EXPECT_EQ(c.faults().stereo_rejected, 1u);
  EXPECT_FALSE(c.last_frame().valid);
}

TEST_F(ControllerTest, ALostImuSitsTheRobotDownThenTurnsTorqueOff) {
  Controller c(config_, model_);
  c.SetPath({{0.0, 0.0}, {5.0, 0.0}});
  robot_.m.joints.q = c.standing_goals();
  for (int i = 0; i < 200; ++i) {
    c.Update(robot_.m, kDt);
    robot_.Advance(c);
  }
  ASSERT_TRUE(c.data().walking);
  const double lost = robot_.m.imu.stamp;
  const auto sitting = kinematics::SittingGoals(config_.robot, config_.controller.sit_height);
  ASSERT_TRUE(sitting.has_value());
  long allocations = 0;
  double stop_began = -1.0;
  while (!c.stopped() && robot_.m.t < 10.0) {
    const long before = g_allocations.load();
    const ControllerStatus status = c.Update(robot_.m, kDt);
    allocations += g_allocations.load() - before;
    if (status == ControllerStatus::kStopping && stop_began < 0.0) stop_began = robot_.m.t;
    // Torque stays on until the robot sits.
    if (!c.stopped()) {
      ASSERT_TRUE(c.commands().torque_enable[0]);
    }
    robot_.Advance(c);
    robot_.m.imu.stamp = lost;  // no IMU sample since
  }
  ASSERT_TRUE(c.stopped());
  EXPECT_EQ(allocations, 0);
  EXPECT_NEAR(stop_began - lost, config_.controller.stale_timeout, 2.0 * kDt);
  EXPECT_EQ(c.supervisor().stop_reason(), Detection::kImuLost);
  EXPECT_TRUE(c.data().safe_stop);
  EXPECT_TRUE(c.commands().safe_stop);
  for (std::size_t i = 0; i < c.commands().q_goal.size(); ++i) {
    EXPECT_NEAR(c.commands().q_goal[i], (*sitting)[i], 1e-12) << "joint " << i;
    EXPECT_FALSE(c.commands().torque_enable[i]);
  }
  // The ramp took sit_time plus the settling hold.
  EXPECT_NEAR(robot_.m.t - stop_began, config_.controller.sit_time + 0.5, 2.0 * kDt);
}

TEST_F(ControllerTest, ALostCameraHandsTheAdaptationToProprioception) {
  config_.adaptation.mode = adaptation::AdaptationMode::kExteroceptive;
  Controller c(config_, model_);
  c.SetPath({{0.0, 0.0}, {5.0, 0.0}});
  robot_.m.joints.q = c.standing_goals();
  adaptation::AdaptationConfig proprio = config_.adaptation;
  proprio.mode = adaptation::AdaptationMode::kProprioceptive;
  double fell_back = -1.0;
  for (int i = 0; i < 300; ++i) {  // no frame at all
    c.Update(robot_.m, kDt);
    if (c.data().camera_fallback && fell_back < 0.0) fell_back = robot_.m.t;
    robot_.Advance(c);
  }
  EXPECT_NEAR(fell_back, config_.controller.camera_timeout, 2.0 * kDt);
  const adaptation::AdaptationOutput want = adaptation::Adapt(proprio, c.data().terrain);
  EXPECT_DOUBLE_EQ(c.data().adaptation.c_virt, want.c_virt);
  EXPECT_DOUBLE_EQ(c.data().adaptation.f_stride, want.f_stride);
  EXPECT_DOUBLE_EQ(c.data().adaptation.h_stride, want.h_stride);
  EXPECT_GT(c.faults().camera_fallback_ticks, 0u);
  EXPECT_FALSE(c.data().safe_stop);
}

TEST_F(ControllerTest, AnUnreachableSitHeightIsAConfigError) {
  config_.controller.sit_height = 0.45;
  EXPECT_THROW(Controller(config_, model_), ConfigError);
}

TEST_F(ControllerTest, UpdateAllocatesNothing) {
  // Combined mode, leg-inertial odometry, camera frames arriving between ticks and a tilted
  // IMU so that the foot plane changes and the inclination law reruns its foot alignments.
  config_.adaptation.mode = adaptation::AdaptationMode::kCombined;
  config_.controller.odometry = estimation::OdometrySource::kLegInertial;
  robot_.model = &model_;
  robot_.stance_load = 30.0;
  Controller c(config_, model_);
  c.SetPath({{0.0, 0.0}, {3.0, 0.0}});
  robot_.m.joints.q = c.standing_goals();
  robot_.m.imu.q_WI = Eigen::Quaterniond(Eigen::AngleAxisd(0.12, Vec3::UnitY()));
  const model::StereoIntrinsics& k = model_.camera_intrinsics();
  SyntheticPair pair(k.width, k.height, 12);
  for (int i = 0; i < 200; ++i) {  // warm up
    c.Update(robot_.m, kDt);
    robot_.Advance(c);
  }
  long in_update = 0;
  for (int i = 0; i < 500; ++i) {
    if (i % 20 == 0) {
      pair.frame.stamp = robot_.m.t;
      c.ProcessStereoFrame(pair.frame);  // camera rate: may allocate (OpenCV), not counted
    }
    const long before = g_allocations.load();
    c.Update(robot_.m, kDt);
    in_update += g_allocations.load() - before;
    robot_.Advance(c);
  }
  EXPECT_EQ(in_update, 0);
  EXPECT_TRUE(c.data().walking);
  EXPECT_EQ(c.faults().stereo_frames, 25u);
  EXPECT_EQ(c.faults().stereo_rejected, 0u);
  // The recompute path ran: the body follows the tilted foot plane.
  EXPECT_NE(c.data().body_pitch_target, 0.0);
}

}  // namespace
}  // namespace weaver::stack

namespace weaver::stack {
namespace {

/// A controller on controller.odometry: vio along (0, 0)-(5, 0), and a kinematic robot standing
/// at its goals with fresh samples at t = 0.
struct VioRig {
  explicit VioRig(StackConfig config_in)
      : config(WithVio(std::move(config_in))),
        model(config.robot, model::CameraConfig{}),
        c(config, model) {
    c.SetPath({{0.0, 0.0}, {5.0, 0.0}});
    robot.m.joints.q = c.standing_goals();
    robot.m.external_pose.available = true;
    robot.m.imu.stamp = 0.0;
    robot.m.joints.stamp = {0.0, 0.0};
  }
  static StackConfig WithVio(StackConfig config) {
    config.controller.odometry = estimation::OdometrySource::kVio;
    return config;
  }
  StackConfig config;
  model::RobotModel model;
  Controller c;
  KinematicRobot robot;
};

// controller.odometry: vio without a single stereo frame: the odometry is blind from the start,
// and once that has lasted vio.max_blind_time the controller stops the robot and says why.
TEST(ControllerVioTest, AnOdometryBlindBeyondItsBoundStopsTheRobot) {
  StackConfig config;
  config.vio.max_blind_time = 2.0;  // blind after vio.blind_after (1 s), lost after 2 s
  VioRig rig(config);
  Controller& c = rig.c;
  KinematicRobot& robot = rig.robot;
  ControllerStatus status = ControllerStatus::kOk;
  double stop_t = -1.0;
  for (int i = 0; i < 400 && stop_t < 0.0; ++i) {
    status = c.Update(robot.m, kDt);
    if (status == ControllerStatus::kStopping) stop_t = robot.m.t;
    robot.Advance(c);
  }
  ASSERT_EQ(status, ControllerStatus::kStopping);
  EXPECT_EQ(c.supervisor().stop_reason(), Detection::kOdometryLost);
  // Without a frame from the first tick: lost once max_blind_time has passed, not before, and
  // blind for the second between blind_after and then.
  EXPECT_GT(stop_t, 2.0);
  EXPECT_LT(stop_t, 2.0 + 3 * kDt);
  EXPECT_GT(c.faults().vio_blind_ticks, 90u);
  EXPECT_LT(c.faults().vio_blind_ticks, 110u);
}

TEST(ControllerVioTest, EveryFrameGetsTheLegsVelocityOverThePeriodEndingAtIt) {
  // The legs' velocity is taken over vio.leg_velocity_period (0.1 s) ending at each frame's
  // tick, so every keyframe gets its leg factor whatever the camera rate (here 6.7 Hz, frames
  // every 15 ticks, which periods counted from the start would miss every other time).
  VioRig rig(StackConfig{});
  Controller& c = rig.c;
  KinematicRobot& robot = rig.robot;
  robot.model = &rig.model;
  robot.stance_load = 30.0;
  const model::StereoIntrinsics& k = rig.model.camera_intrinsics();
  SyntheticPair pair(k.width, k.height, 12);
  robot.m.imu.f_I = Vec3(0.0, 0.0, kGravity);  // level; the body's accelerations left out
  for (int i = 0; i < 300; ++i) {
    ++robot.m.imu.count;
    c.Update(robot.m, kDt);
    if (i % 15 == 14) {
      pair.frame.stamp = robot.m.t;
      c.ProcessStereoFrame(pair.frame);
    }
    robot.Advance(c);
  }
  ASSERT_NE(c.vio_counters(), nullptr);
  EXPECT_EQ(c.vio_counters()->frames, 20u);
  EXPECT_EQ(c.vio_counters()->leg_factor_frames, 20u);
}

// A NaN on one joint rejects the tick (the goals are held), but the IMU's samples of those
// ticks still reach the odometry: on the grass course four samples lost to a 0.03 s glitch, in
// the robot's hard stop as it held its goals, set the window's velocity off by about 0.2 m/s and
// it diverged within 5 s (the fault campaign's nan_glitch, session 19).
TEST(ControllerVioTest, AGlitchOnTheJointsDoesNotCutTheImuStream) {
  VioRig rig(StackConfig{});
  Controller& c = rig.c;
  KinematicRobot& robot = rig.robot;
  robot.m.imu.f_I = Vec3(0.0, 0.0, kGravity);
  int rejected = 0;
  for (int i = 0; i < 100; ++i) {
    ++robot.m.imu.count;
    Measurements m = robot.m;
    if (i >= 50 && i < 54) m.joints.q[3] = std::numeric_limits<double>::quiet_NaN();
    if (i >= 60 && i < 62) m.imu.f_I.x() = std::numeric_limits<double>::quiet_NaN();
    if (c.Update(m, kDt) == ControllerStatus::kRejected) ++rejected;
    robot.Advance(c);
  }
  EXPECT_EQ(rejected, 4);  // a non-finite acceleration alone rejects nothing
  ASSERT_NE(c.vio_counters(), nullptr);
  EXPECT_EQ(c.vio_counters()->imu_queued, 98u);  // all but the two non-finite samples
}

}  // namespace
}  // namespace weaver::stack
