#include "weaver/stack/fault_injector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace weaver::stack {
namespace {

constexpr double kDt = 0.01;
constexpr int kW = 8;
constexpr int kH = 4;

// A robot whose every reading changes each tick (so that held data can be told apart), with a
// stereo pair every other tick.
class FakeRobot final : public RobotInterface {
 public:
  void Start(const JointCommands&) override {}
  RobotStatus WaitForTick() override {
    t_ += kDt;
    ++tick_;
    return RobotStatus::kOk;
  }
  RobotStatus Read(Measurements* m) override {
    m->t = t_;
    m->imu.stamp = t_;
    m->imu.count = tick_;
    m->imu.omega_I = Vec3(0.01, 0.02, 0.03);
    const auto tick = static_cast<double>(tick_);
    for (std::size_t i = 0; i < m->joints.q.size(); ++i) {
      m->joints.q[i] = 0.001 * tick + 0.01 * static_cast<double>(i);
    }
    m->joints.stamp = {t_, t_};
    m->joints.count = {tick_, tick_};
    m->joints.flags.fill(kServoOk);
    m->power.voltage = 12.0 + 0.001 * tick;
    m->power.stamp = t_;
    return RobotStatus::kOk;
  }
  bool ReadStereo(StereoFrame* f) override {
    if (tick_ % 2 != 0) return false;
    left_.assign(kW * kH * 3, static_cast<std::uint8_t>(100 + tick_ % 50));
    right_ = left_;
    f->left = left_.data();
    f->right = right_.data();
    f->width = kW;
    f->height = kH;
    f->channels = 3;
    f->stamp = t_;
    return true;
  }
  RobotStatus Write(const JointCommands& c) override {
    written = c;
    return RobotStatus::kOk;
  }
  void Stop() override {}
  double control_period() const override { return kDt; }

  JointCommands written;

 private:
  double t_ = 0.0;
  std::uint64_t tick_ = 0;
  std::vector<std::uint8_t> left_, right_;
};

FaultSpec Spec(FaultKind kind, double at, double duration, int target = 0, double mag = 0.0) {
  FaultSpec f;
  f.kind = kind;
  f.at_s = at;
  f.duration_s = duration;
  f.target = target;
  f.magnitude = mag;
  return f;
}

// Ticks until t >= until, returning the last measurements.
Measurements RunTo(FaultInjector& inj, double until) {
  Measurements m;
  while (m.t < until - 1e-9) {
    inj.WaitForTick();
    inj.Read(&m);
    StereoFrame f;
    inj.ReadStereo(&f);
    inj.Write(JointCommands{});
  }
  return m;
}

TEST(FaultInjectorTest, NothingScheduledChangesNothing) {
  FakeRobot robot;
  FaultInjector inj(robot, {}, kW, kH, 3, 1);
  FakeRobot twin;
  for (int k = 0; k < 20; ++k) {
    inj.WaitForTick();
    twin.WaitForTick();
    Measurements a, b;
    inj.Read(&a);
    twin.Read(&b);
    ASSERT_EQ(a.joints.q, b.joints.q);
    ASSERT_EQ(a.imu.stamp, b.imu.stamp);
  }
}

TEST(FaultInjectorTest, ImuDropoutHoldsTheSampleForItsDurationThenEnds) {
  FakeRobot robot;
  FaultInjector inj(robot, {Spec(FaultKind::kImuDropout, 0.095, 0.2)}, kW, kH, 3, 1);
  const Measurements before = RunTo(inj, 0.09);
  const Measurements during = RunTo(inj, 0.25);
  EXPECT_DOUBLE_EQ(during.imu.stamp, before.imu.stamp);
  EXPECT_EQ(during.imu.count, before.imu.count);
  EXPECT_DOUBLE_EQ(during.joints.stamp[0], during.t);  // the rest is untouched
  const Measurements after = RunTo(inj, 0.4);
  EXPECT_DOUBLE_EQ(after.imu.stamp, after.t);
  ASSERT_EQ(inj.injections().size(), 1u);
  EXPECT_NEAR(inj.injections()[0].started_s, 0.1, 1e-9);
  EXPECT_NEAR(inj.injections()[0].ended_s, 0.3, kDt + 1e-9);
}

TEST(FaultInjectorTest, StaleStampsKeepTheCountGoing) {
  FakeRobot robot;
  FaultInjector inj(robot, {Spec(FaultKind::kImuStaleStamp, 0.05, 1.0)}, kW, kH, 3, 1);
  const Measurements a = RunTo(inj, 0.1);
  const Measurements b = RunTo(inj, 0.2);
  EXPECT_DOUBLE_EQ(a.imu.stamp, b.imu.stamp);
  EXPECT_GT(b.imu.count, a.imu.count);
}

TEST(FaultInjectorTest, BusTimeoutHoldsOneBusAndFlagsItsServos) {
  FakeRobot robot;
  FaultInjector inj(robot, {Spec(FaultKind::kBusTimeout, 0.05, 1.0, 1)}, kW, kH, 3, 1);
  const Measurements a = RunTo(inj, 0.1);
  const Measurements b = RunTo(inj, 0.2);
  for (LegId leg : kAllLegs) {
    const auto i = static_cast<std::size_t>(JointIndex(leg, JointId{}));
    if (BusOf(leg) == 1) {
      EXPECT_EQ(b.joints.q[i], a.joints.q[i]);
      EXPECT_TRUE(b.joints.flags[i] & kServoNoReply);
    } else {
      EXPECT_GT(b.joints.q[i], a.joints.q[i]);
      EXPECT_EQ(b.joints.flags[i], kServoOk);
    }
  }
  EXPECT_DOUBLE_EQ(b.joints.stamp[1], a.joints.stamp[1]);
  EXPECT_DOUBLE_EQ(b.joints.stamp[0], b.t);
}

TEST(FaultInjectorTest, TrippedServosAndDeadLegsLoseTheirTorque) {
  FakeRobot robot;
  FaultInjector inj(
      robot,
      {Spec(FaultKind::kServoOverload, 0.05, 1.0, 2), Spec(FaultKind::kDeadLeg, 0.05, 1.0, 6)}, kW,
      kH, 3, 1);
  const Measurements m = RunTo(inj, 0.1);
  EXPECT_TRUE(m.joints.flags[2] & kServoOverload);
  EXPECT_FALSE(robot.written.torque_enable[2]);
  const LegId six = static_cast<LegId>(5);
  for (int j = 0; j < kJointsPerLeg; ++j) {
    const auto i = static_cast<std::size_t>(JointIndex(six, static_cast<JointId>(j)));
    EXPECT_TRUE(m.joints.flags[i] & kServoNoReply);
    EXPECT_FALSE(robot.written.torque_enable[i]);
  }
  EXPECT_TRUE(robot.written.torque_enable[0]);
}

TEST(FaultInjectorTest, BadReadingsAndPowerLoss) {
  FakeRobot robot;
  FaultInjector inj(
      robot,
      {Spec(FaultKind::kNanReading, 0.05, 1.0, 4), Spec(FaultKind::kOutOfRange, 0.05, 1.0, 9, 7.5),
       Spec(FaultKind::kPowerLoss, 0.05, 1.0), Spec(FaultKind::kImuBias, 0.05, 1.0, 0, 0.3)},
      kW, kH, 3, 1);
  const Measurements a = RunTo(inj, 0.1);
  const Measurements b = RunTo(inj, 0.2);
  EXPECT_TRUE(std::isnan(b.joints.q[4]));
  EXPECT_DOUBLE_EQ(b.joints.q[9], 7.5);
  EXPECT_DOUBLE_EQ(b.power.stamp, a.power.stamp);
  EXPECT_DOUBLE_EQ(b.power.voltage, a.power.voltage);
  EXPECT_NEAR(b.imu.omega_I.x(), 0.31, 1e-12);
  EXPECT_NEAR(b.imu.omega_I.z(), 0.03, 1e-12);
}

TEST(FaultInjectorTest, CameraFaults) {
  // Blackout: no frame at all.
  {
    FakeRobot robot;
    FaultInjector inj(robot, {Spec(FaultKind::kCameraBlackout, 0.05, 1.0)}, kW, kH, 3, 1);
    RunTo(inj, 0.1);
    for (int k = 0; k < 10; ++k) {
      inj.WaitForTick();
      StereoFrame f;
      ASSERT_FALSE(inj.ReadStereo(&f));
    }
  }
  // Frozen: the last pair before the fault, stamp and all, again and again.
  {
    FakeRobot robot;
    FaultInjector inj(robot, {Spec(FaultKind::kCameraFrozen, 0.05, 1.0)}, kW, kH, 3, 1);
    double last_stamp = -1.0;
    Measurements m;
    while (m.t < 0.2) {
      inj.WaitForTick();
      inj.Read(&m);
      StereoFrame f;
      if (inj.ReadStereo(&f)) {
        if (m.t > 0.06) {
          EXPECT_DOUBLE_EQ(f.stamp, last_stamp);
        } else {
          last_stamp = f.stamp;
        }
      }
    }
  }
  // Noise: pixels differ from the clean image, by about sigma.
  {
    FakeRobot robot;
    FaultInjector inj(robot, {Spec(FaultKind::kCameraNoise, 0.0, 1.0, 0, 20.0)}, kW, kH, 3, 7);
    Measurements m;
    inj.WaitForTick();
    inj.Read(&m);
    inj.WaitForTick();
    inj.Read(&m);
    StereoFrame f;
    ASSERT_TRUE(inj.ReadStereo(&f));
    double sum2 = 0.0;
    const int n = kW * kH * 3;
    const double clean = 100 + 2 % 50;
    for (int k = 0; k < n; ++k) sum2 += (f.left[k] - clean) * (f.left[k] - clean);
    EXPECT_NEAR(std::sqrt(sum2 / n), 20.0, 8.0);
  }
}

TEST(FaultInjectorTest, TargetsOutOfRangeAreRejectedAtSetup) {
  FakeRobot robot;
  EXPECT_THROW(FaultInjector(robot, {Spec(FaultKind::kBusTimeout, 0, 1, 2)}, kW, kH, 3, 1),
               std::invalid_argument);
  EXPECT_THROW(FaultInjector(robot, {Spec(FaultKind::kDeadLeg, 0, 1, 0)}, kW, kH, 3, 1),
               std::invalid_argument);
  EXPECT_THROW(FaultInjector(robot, {Spec(FaultKind::kNanReading, 0, 1, 30)}, kW, kH, 3, 1),
               std::invalid_argument);
}

TEST(FaultInjectorTest, ASegmentStartWaitsForTheBody) {
  FakeRobot robot;
  FaultSpec f = Spec(FaultKind::kPowerLoss, 0.0, 1.0);
  f.at_x = 2.0;
  FaultInjector inj(robot, {f}, kW, kH, 3, 1);
  RunTo(inj, 0.2);
  EXPECT_FALSE(inj.injections()[0].active);
  inj.SetCoursePosition(2.5);
  RunTo(inj, 0.3);
  EXPECT_TRUE(inj.injections()[0].active);
}

}  // namespace
}  // namespace weaver::stack
