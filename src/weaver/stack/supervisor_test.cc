#include "weaver/stack/supervisor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "weaver/kinematics/leg_kinematics.h"

namespace weaver::stack {
namespace {

constexpr double kDt = 0.01;  // 100 Hz control tick

// A healthy robot standing still: every group fresh at each tick, the standing pose.
struct Feed {
  model::RobotModel model{model::RobotConfig{}};
  ControllerConfig config;
  Measurements m;
  Feed() {
    for (LegId leg : kAllLegs) {
      const Vec5 q = kinematics::StanceJointAngles(model, leg);
      for (int j = 0; j < kJointsPerLeg; ++j) {
        m.joints.q[static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)))] = q[j];
      }
    }
  }
  // The next tick with fresh data (what `stale` names is left as it was).
  void Tick(bool imu = true, bool joints = true, bool power = true) {
    m.t += kDt;
    if (imu) {
      m.imu.stamp = m.t;
      ++m.imu.count;
    }
    if (joints) {
      m.joints.stamp = {m.t, m.t};
      ++m.joints.count[0];
      ++m.joints.count[1];
    }
    if (power) {
      m.power.stamp = m.t;
      ++m.power.count;
    }
  }
};

// The first event of a detection, or nullptr.
const FaultEvent* Find(const Supervisor& s, Detection d) {
  for (int k = 0; k < s.num_events(); ++k) {
    if (s.events()[static_cast<std::size_t>(k)].what == d) return &s.events()[k];
  }
  return nullptr;
}

TEST(SupervisorTest, HealthyRobotRaisesNothing) {
  Feed f;
  Supervisor s(f.config, f.model, true);
  for (int k = 0; k < 500; ++k) {
    f.Tick();
    if (k % 20 == 0) {
      ASSERT_TRUE(s.OnStereoFrame(f.m.t, f.m.t));
      s.OnStereoResult(true, f.m.t);
    }
    const SupervisorDecision& d = s.Update(f.m);
    ASSERT_FALSE(d.reject_tick || d.safe_stop || d.camera_fallback || d.gyro_from_attitude);
  }
  EXPECT_EQ(s.num_events(), 0);
}

TEST(SupervisorTest, LostImuStopsAfterTheStaleTimeout) {
  Feed f;
  Supervisor s(f.config, f.model, false);
  for (int k = 0; k < 10; ++k) {
    f.Tick();
    s.Update(f.m);
  }
  const double lost_at = f.m.t;
  while (!s.decision().safe_stop && f.m.t < 1.0) {
    f.Tick(false);
    s.Update(f.m);
  }
  ASSERT_TRUE(s.decision().safe_stop);
  EXPECT_EQ(s.stop_reason(), Detection::kImuLost);
  // Detected on the first tick the sample is older than the timeout, not before.
  EXPECT_GT(s.stop_time() - lost_at, f.config.stale_timeout);
  EXPECT_LE(s.stop_time() - lost_at, f.config.stale_timeout + 1.5 * kDt);
  ASSERT_NE(Find(s, Detection::kImuLost), nullptr);
  EXPECT_EQ(Find(s, Detection::kImuLost)->response, Response::kSafeStop);
}

TEST(SupervisorTest, StaleStampsAreToldApartFromALostImu) {
  Feed f;
  Supervisor s(f.config, f.model, false);
  f.Tick();
  s.Update(f.m);
  for (int k = 0; k < 20; ++k) {
    f.Tick(false);
    ++f.m.imu.count;  // samples keep coming, their stamp does not move
    s.Update(f.m);
  }
  EXPECT_TRUE(s.decision().safe_stop);
  EXPECT_EQ(s.stop_reason(), Detection::kImuStaleStamp);
  EXPECT_EQ(Find(s, Detection::kImuLost), nullptr);
}

TEST(SupervisorTest, GyroBiasIsCaughtAgainstTheAttitudeAndReplaced) {
  Feed f;
  Supervisor s(f.config, f.model, false);
  // A consistent rotation first: the gyro agrees with the attitude's rate.
  const Vec3 omega(0.2, -0.1, 0.05);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k = 0; k < 200; ++k) {
    f.Tick();
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(omega.norm() * kDt, omega.normalized()));
    f.m.imu.q_WI = q;
    f.m.imu.omega_I = omega;
    ASSERT_FALSE(s.Update(f.m).gyro_from_attitude) << "tick " << k;
  }
  EXPECT_NEAR((s.decision().omega_from_attitude - omega).norm(), 0.0, 1e-6);
  // A bias step of 4 limits: replaced within a few time constants.
  const double bias = 4.0 * f.config.gyro_bias_limit;
  double caught = -1.0;
  const double t0 = f.m.t;
  for (int k = 0; k < 300 && caught < 0.0; ++k) {
    f.Tick();
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(omega.norm() * kDt, omega.normalized()));
    f.m.imu.q_WI = q;
    f.m.imu.omega_I = omega + Vec3(bias, 0.0, 0.0);
    if (s.Update(f.m).gyro_from_attitude) caught = f.m.t - t0;
  }
  ASSERT_GT(caught, 0.0);
  EXPECT_LT(caught, 3.0 * f.config.gyro_bias_window);
  EXPECT_FALSE(s.decision().safe_stop);
  ASSERT_NE(Find(s, Detection::kImuInconsistent), nullptr);
  EXPECT_EQ(Find(s, Detection::kImuInconsistent)->response, Response::kGyroFromAttitude);
}

TEST(SupervisorTest, AMissingReplyRidesThroughALostBusStops) {
  Feed f;
  Supervisor s(f.config, f.model, false);
  f.Tick();
  s.Update(f.m);
  f.Tick();
  f.m.joints.flags[4] = kServoNoReply;
  s.Update(f.m);
  ASSERT_NE(Find(s, Detection::kBusNoReply), nullptr);
  EXPECT_EQ(Find(s, Detection::kBusNoReply)->where, 4);
  EXPECT_EQ(Find(s, Detection::kBusNoReply)->response, Response::kRideThrough);
  EXPECT_FALSE(s.decision().safe_stop);
  f.m.joints.flags[4] = kServoOk;
  // Bus 1 goes silent: its stamp stops.
  for (int k = 0; k < 20; ++k) {
    f.Tick();
    f.m.joints.stamp[1] = 0.02;
    s.Update(f.m);
  }
  EXPECT_TRUE(s.decision().safe_stop);
  EXPECT_EQ(s.stop_reason(), Detection::kBusLost);
  EXPECT_EQ(Find(s, Detection::kBusLost)->where, 1);
}

TEST(SupervisorTest, ServoErrorsStopUnlessTurnedOff) {
  for (const bool stop : {true, false}) {
    Feed f;
    f.config.stop_on_servo_error = stop;
    Supervisor s(f.config, f.model, false);
    f.Tick();
    f.m.joints.flags[7] = kServoOverheat | kServoTorqueOff;
    s.Update(f.m);
    ASSERT_NE(Find(s, Detection::kServoError), nullptr);
    EXPECT_EQ(Find(s, Detection::kServoError)->where, 7);
    EXPECT_EQ(s.decision().safe_stop, stop);
  }
}

TEST(SupervisorTest, ADeadLegIsNamedByItsPaperNumber) {
  Feed f;
  Supervisor s(f.config, f.model, false);
  f.Tick();
  for (int j = 0; j < kJointsPerLeg; ++j) {
    f.m.joints
        .flags[static_cast<std::size_t>(JointIndex(LegId::kRightMiddle, static_cast<JointId>(j)))] =
        kServoNoReply | kServoTorqueOff;
  }
  s.Update(f.m);
  ASSERT_NE(Find(s, Detection::kLegDead), nullptr);
  EXPECT_EQ(Find(s, Detection::kLegDead)->where, PaperNumber(LegId::kRightMiddle));
  EXPECT_TRUE(s.decision().safe_stop);
}

TEST(SupervisorTest, BadReadingsHoldTheGoalsAndStopOnlyWhenTheyLast) {
  Feed f;
  Supervisor s(f.config, f.model, false);
  f.Tick();
  s.Update(f.m);
  // A NaN for three ticks: rejected, no stop.
  const double q_ok = f.m.joints.q[3];
  for (int k = 0; k < 3; ++k) {
    f.Tick();
    f.m.joints.q[3] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(s.Update(f.m).reject_tick);
  }
  f.Tick();
  f.m.joints.q[3] = q_ok;
  EXPECT_FALSE(s.Update(f.m).reject_tick);
  EXPECT_FALSE(s.decision().safe_stop);
  ASSERT_NE(Find(s, Detection::kNanReading), nullptr);
  EXPECT_EQ(Find(s, Detection::kNanReading)->where, 3);
  // An impact's acceleration spike is no fault (the controller does not read the
  // accelerometer), but a rate beyond the gyro's full scale is.
  f.Tick();
  f.m.imu.f_I = Vec3(0.0, 0.0, 80.0);
  EXPECT_FALSE(s.Update(f.m).reject_tick);
  f.m.imu.f_I = Vec3::Zero();
  f.Tick();
  f.m.imu.omega_I = Vec3(6.0, 0.0, 0.0);
  EXPECT_TRUE(s.Update(f.m).reject_tick);
  f.m.imu.omega_I = Vec3::Zero();
  f.Tick();
  EXPECT_FALSE(s.Update(f.m).reject_tick);
  // Out of range for longer than the stale timeout: stop.
  for (int k = 0; k < 20; ++k) {
    f.Tick();
    f.m.joints.q[5] = 9.0;
    s.Update(f.m);
  }
  ASSERT_NE(Find(s, Detection::kOutOfRange), nullptr);
  EXPECT_EQ(Find(s, Detection::kOutOfRange)->where, -1);  // the gyro first
  const FaultEvent& last = s.events()[static_cast<std::size_t>(s.num_events() - 1)];
  EXPECT_EQ(last.what, Detection::kOutOfRange);
  EXPECT_EQ(last.where, 5);  // then servo 5
  EXPECT_TRUE(s.decision().safe_stop);
  EXPECT_EQ(s.stop_reason(), Detection::kOutOfRange);
}

TEST(SupervisorTest, APowerSensorLossIsLoggedOnly) {
  Feed f;
  Supervisor s(f.config, f.model, false);
  for (int k = 0; k < 100; ++k) {
    f.Tick(true, true, k < 10);
    s.Update(f.m);
  }
  ASSERT_NE(Find(s, Detection::kPowerLost), nullptr);
  EXPECT_EQ(Find(s, Detection::kPowerLost)->response, Response::kNone);
  EXPECT_FALSE(s.decision().safe_stop);
  // A robot without a battery sensor (never sampled) has nothing to lose.
  Feed g;
  Supervisor s2(g.config, g.model, false);
  for (int k = 0; k < 100; ++k) {
    g.Tick(true, true, false);
    s2.Update(g.m);
  }
  EXPECT_EQ(Find(s2, Detection::kPowerLost), nullptr);
}

TEST(SupervisorTest, ALostCameraFallsBackAndRecovers) {
  Feed f;
  Supervisor s(f.config, f.model, true);
  double fell_back = -1.0;
  for (int k = 0; k < 300; ++k) {
    f.Tick();
    if (s.Update(f.m).camera_fallback && fell_back < 0.0) fell_back = f.m.t;
  }
  EXPECT_NEAR(fell_back, f.config.camera_timeout, 1.5 * kDt);
  ASSERT_TRUE(s.OnStereoFrame(f.m.t, f.m.t));
  s.OnStereoResult(true, f.m.t);
  f.Tick();
  EXPECT_FALSE(s.Update(f.m).camera_fallback);
  // Without a camera mode, missing frames do not matter.
  Feed g;
  Supervisor blind(g.config, g.model, false);
  for (int k = 0; k < 300; ++k) {
    g.Tick();
    ASSERT_FALSE(blind.Update(g.m).camera_fallback);
  }
}

TEST(SupervisorTest, AFrameWhoseStampDoesNotAdvanceIsFrozen) {
  Feed f;
  Supervisor s(f.config, f.model, true);
  EXPECT_TRUE(s.OnStereoFrame(0.2, 0.2));
  EXPECT_FALSE(s.OnStereoFrame(0.2, 0.4));
  EXPECT_TRUE(s.OnStereoFrame(0.6, 0.6));
  ASSERT_NE(Find(s, Detection::kCameraFrozen), nullptr);
  EXPECT_DOUBLE_EQ(Find(s, Detection::kCameraFrozen)->t, 0.4);
}

TEST(SupervisorTest, TheEventLogCountsWhatDoesNotFit) {
  Feed f;
  Supervisor s(f.config, f.model, false);
  for (int k = 0; k < 2 * kMaxFaultEvents; ++k) {
    f.Tick();
    f.m.joints.flags[0] = (k % 2 == 0) ? kServoNoReply : kServoOk;
    s.Update(f.m);
  }
  EXPECT_EQ(s.num_events(), kMaxFaultEvents);
  EXPECT_EQ(s.events_dropped(), 0u);
  for (int k = 0; k < 10; ++k) {
    f.Tick();
    f.m.joints.flags[0] = (k % 2 == 0) ? kServoNoReply : kServoOk;
    s.Update(f.m);
  }
  EXPECT_EQ(s.events_dropped(), 5u);
}

TEST(FaultsTest, NamesRoundTripAndEveryKindHasADetection) {
  for (int k = 0; k < kNumFaultKinds; ++k) {
    const auto kind = static_cast<FaultKind>(k);
    ASSERT_EQ(ParseFaultKind(FaultKindName(kind)), kind);
    bool detected = false;
    for (int d = 0; d < kNumDetections; ++d) detected |= Detects(static_cast<Detection>(d), kind);
    EXPECT_TRUE(detected) << FaultKindName(kind);
  }
  EXPECT_EQ(ParseFaultKind("cosmic_ray"), std::nullopt);
  EXPECT_TRUE(MandatesStop(FaultKind::kImuDropout, 0.01, 0.1));
  EXPECT_FALSE(MandatesStop(FaultKind::kBusTimeout, 0.05, 0.1));
  EXPECT_TRUE(MandatesStop(FaultKind::kBusTimeout, 0.5, 0.1));
  EXPECT_FALSE(MandatesStop(FaultKind::kCameraBlackout, 100.0, 0.1));
}

}  // namespace
}  // namespace weaver::stack
