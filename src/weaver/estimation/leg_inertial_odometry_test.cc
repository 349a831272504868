#include "weaver/estimation/leg_inertial_odometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace weaver::estimation {
namespace {

constexpr double kDt = 0.01;           // control period [s]
constexpr double kStridePeriod = 1.0;  // [s]
constexpr double kDuty = 0.55;         // stance fraction; > 0.5 gives double support

/// A synthetic tripod walk: the body follows a smooth 6-DoF trajectory, stance feet are fixed
/// in W, swing feet move freely (their values must not matter).
class SyntheticWalk {
 public:
  SyntheticWalk() {
    for (int i = 0; i < kOdometryFeet; ++i) {
      const double angle = kPi / 6.0 + kPi / 3.0 * i;
      nominal_p_BF_[i] = Vec3(0.35 * std::cos(angle), 0.3 * std::sin(angle), -0.2);
    }
  }

  static PoseEstimate TruePose(double t) {
    PoseEstimate pose;
    pose.p_WB = Vec3(0.2 * t, 0.05 * std::sin(t), 0.2 + 0.01 * std::sin(3.0 * t));
    pose.yaw = WrapToPi(0.3 * t + 3.0);  // crosses +-pi during the walk
    pose.roll = 0.05 * std::sin(2.0 * t);
    pose.pitch = 0.04 * std::cos(1.5 * t);
    pose.stamp = t;
    pose.valid = true;
    return pose;
  }

  /// Tripod {0, 2, 4} is in stance for phase [0, kDuty), tripod {1, 3, 5} from 0.5 on,
  /// wrapping, so both are down at the start of each half stride.
  static bool InStance(int leg, double t) {
    const double offset = (leg % 2 == 0) ? 0.0 : 0.5;
    double phase = std::fmod(t / kStridePeriod - offset, 1.0);
    if (phase < 0.0) phase += 1.0;
    return phase < kDuty;
  }

  LegInertialMeasurement Measure(double t) {
    const PoseEstimate pose = TruePose(t);
    const Mat3 R_WB = FromRollPitchYaw({pose.roll, pose.pitch, pose.yaw});
    LegInertialMeasurement m;
    m.stamp = t;
    m.rpy_WB = {pose.roll, pose.pitch, pose.yaw};
    for (int i = 0; i < kOdometryFeet; ++i) {
      const bool stance = InStance(i, t);
      // A foot touching down is placed at its nominal spot and stays there in W.
      if (stance && !was_stance_[i]) p_WF_[i] = pose.p_WB + R_WB * nominal_p_BF_[i];
      was_stance_[i] = stance;
      m.stance[i] = stance;
      m.p_BF[i] = stance ? Vec3(R_WB.transpose() * (p_WF_[i] - pose.p_WB))
                         : Vec3(nominal_p_BF_[i] + Vec3(0.0, 0.0, 0.05 + 0.1 * t));
    }
    return m;
  }

 private:
  std::array<Vec3, kOdometryFeet> nominal_p_BF_{};
  std::array<Vec3, kOdometryFeet> p_WF_{};
  std::array<bool, kOdometryFeet> was_stance_{};
};

TEST(LegInertialOdometryTest, RecoversTheTrueTrajectoryFromExactData) {
  SyntheticWalk walk;
  LegInertialOdometry odometry;
  odometry.Reset(SyntheticWalk::TruePose(0.0));
  double max_error = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * kDt;
    const LegOdometryStatus status = odometry.Update(walk.Measure(t));
    EXPECT_EQ(status, k == 0 ? LegOdometryStatus::kFirst : LegOdometryStatus::kUpdated) << t;
    max_error =
        std::max(max_error, (odometry.estimate().p_WB - SyntheticWalk::TruePose(t).p_WB).norm());
  }
  // Exact kinematics: only rounding accumulates over 2000 ticks.
  EXPECT_LT(max_error, 1e-9);
  EXPECT_NEAR(odometry.estimate().yaw, SyntheticWalk::TruePose(20.0).yaw, 1e-12);
  EXPECT_EQ(odometry.no_support_count(), 0);
  EXPECT_EQ(odometry.source(), OdometrySource::kLegInertial);
}

TEST(LegInertialOdometryTest, NoisyFootPositionsDriftLittle) {
  SyntheticWalk walk;
  LegInertialOdometry odometry;
  odometry.Reset(SyntheticWalk::TruePose(0.0));
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5e-3);  // 0.5 mm joint-encoder level noise
  for (int k = 0; k <= 2000; ++k) {
    LegInertialMeasurement m = walk.Measure(k * kDt);
    for (Vec3& p : m.p_BF) p += Vec3(noise(rng), noise(rng), noise(rng));
    odometry.Update(m);
  }
  const double error = (odometry.estimate().p_WB - SyntheticWalk::TruePose(20.0).p_WB).norm();
  // The median picks a different foot from tick to tick, so the per-tick noise does not
  // telescope as it would in a mean (each reading added once and subtracted once): it walks,
  // about 2 cm over the 2000 ticks here (measured). 4 cm, 1 % of the 4 m walked, bounds that;
  // a bias or a wrong sign would show as decimetres to metres.
  EXPECT_LT(error, 0.04);
  EXPECT_GT(error, 0.0);
}

TEST(LegInertialOdometryTest, OneSlippingFootOfThreeOrMoreDoesNotMoveTheEstimate) {
  // Foot 0 slides 1 mm per tick in B's x through each of its stances, while three to six feet
  // are down: the median ignores it (a mean would carry a third to a sixth of it, ~0.2-0.4 m).
  SyntheticWalk walk;
  LegInertialOdometry odometry;
  odometry.Reset(SyntheticWalk::TruePose(0.0));
  double slid = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * kDt;
    LegInertialMeasurement m = walk.Measure(t);
    slid = m.stance[0] ? slid + 1e-3 : 0.0;
    m.p_BF[0].x() += slid;
    odometry.Update(m);
  }
  EXPECT_LT((odometry.estimate().p_WB - SyntheticWalk::TruePose(20.0).p_WB).norm(), 1e-9);
}

TEST(LegInertialOdometryTest, HoldsPositionWithoutSupportAndRejectsBadInput) {
  SyntheticWalk walk;
  LegInertialOdometry odometry;
  EXPECT_EQ(odometry.Update(walk.Measure(0.0)), LegOdometryStatus::kNotStarted);
  odometry.Reset(SyntheticWalk::TruePose(0.0));
  EXPECT_EQ(odometry.Update(walk.Measure(0.0)), LegOdometryStatus::kFirst);
  EXPECT_EQ(odometry.Update(walk.Measure(kDt)), LegOdometryStatus::kUpdated);

  LegInertialMeasurement airborne = walk.Measure(2 * kDt);
  airborne.stance.fill(false);
  const Vec3 before = odometry.estimate().p_WB;
  EXPECT_EQ(odometry.Update(airborne), LegOdometryStatus::kNoSupport);
  EXPECT_EQ(odometry.estimate().p_WB, before);
  EXPECT_EQ(odometry.no_support_count(), 1);

  LegInertialMeasurement stale = walk.Measure(2 * kDt);
  EXPECT_EQ(odometry.Update(stale), LegOdometryStatus::kRejected);
  LegInertialMeasurement nan = walk.Measure(3 * kDt);
  nan.p_BF[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(odometry.Update(nan), LegOdometryStatus::kRejected);
  EXPECT_EQ(odometry.rejected_count(), 2);
  EXPECT_TRUE(odometry.estimate().p_WB.allFinite());
}

}  // namespace
}  // namespace weaver::estimation
