#include "weaver/estimation/odometry_anchor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "weaver/common/angles.h"

namespace weaver::estimation {
namespace {

PoseEstimate Pose(double x, double y, double z, double yaw) {
  PoseEstimate p;
  p.p_WB = Vec3(x, y, z);
  p.yaw = yaw;
  p.roll = 0.01;
  p.pitch = -0.02;
  p.valid = true;
  return p;
}

// Round-off of a handful of trigonometric operations on metre-sized values.
constexpr double kExact = 1e-12;

TEST(OdometryAnchorTest, CorrectionBetweenMapsBaseOntoFusedForRandomPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  std::uniform_real_distribution<double> a(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    const PoseEstimate base = Pose(u(rng), u(rng), 0.1 * u(rng), a(rng));
    const PoseEstimate fused = Pose(u(rng), u(rng), 0.1 * u(rng), a(rng));
    const PoseEstimate mapped = ApplyCorrection(CorrectionBetween(base, fused), base);
    EXPECT_LT((mapped.p_WB - fused.p_WB).norm(), kExact);
    EXPECT_LT(std::abs(WrapToPi(mapped.yaw - fused.yaw)), kExact);
    EXPECT_EQ(mapped.roll, base.roll);  // roll and pitch stay the IMU's
    EXPECT_EQ(mapped.pitch, base.pitch);
  }
}

TEST(OdometryAnchorTest, WithoutAFixThePoseIsTheBase) {
  OdometryAnchor anchor(0.5);
  const PoseEstimate base = Pose(3.0, -1.0, 0.12, 0.4);
  const PoseEstimate out = anchor.Apply(base, 0.01);
  EXPECT_LT((out.p_WB - base.p_WB).norm(), kExact);
  EXPECT_NEAR(out.yaw, base.yaw, kExact);
}

TEST(OdometryAnchorTest, GlidesToAFixWithoutJumps) {
  const double tau = 0.5;
  const double dt = 0.01;
  OdometryAnchor anchor(tau);
  // The base drifts: at the fix it says (10, 0) heading 0, the truth was (10.4, 0.3), 0.1 rad.
  const PoseEstimate base_at_fix = Pose(10.0, 0.0, 0.1, 0.0);
  ASSERT_TRUE(anchor.Correct(base_at_fix, Pose(10.4, 0.3, 0.1, 0.1)));
  PoseEstimate previous = anchor.Apply(base_at_fix, 0.0);
  // The base keeps walking along x at 0.3 m/s; no tick may move the output by more than the
  // base's own step plus the glide's share of the remaining error (0.5 m, 0.1 rad).
  for (int k = 1; k <= 500; ++k) {
    const PoseEstimate base = Pose(10.0 + 0.003 * k, 0.0, 0.1, 0.0);
    const PoseEstimate out = anchor.Apply(base, dt);
    const double step = (out.p_WB - previous.p_WB).norm();
    EXPECT_LT(step, 0.003 + (dt / tau) * 0.6) << "tick " << k;
    EXPECT_LT(std::abs(WrapToPi(out.yaw - previous.yaw)), (dt / tau) * 0.1 + kExact);
    previous = out;
  }
  // After 10 time constants the correction is the fix's: the base's pose at the fix maps onto
  // the fix.
  const PoseEstimate at_fix = ApplyCorrection(anchor.correction(), base_at_fix);
  EXPECT_NEAR(at_fix.p_WB.x(), 10.4, 1e-3);
  EXPECT_NEAR(at_fix.p_WB.y(), 0.3, 1e-3);
  EXPECT_NEAR(at_fix.yaw, 0.1, 1e-4);
}

TEST(OdometryAnchorTest, InvalidOrNonFiniteFixesAreIgnored) {
  OdometryAnchor anchor(0.5);
  const PoseEstimate base = Pose(1.0, 2.0, 0.1, 0.3);
  PoseEstimate bad = Pose(1.0, 2.0, 0.1, 0.3);
  bad.valid = false;
  EXPECT_FALSE(anchor.Correct(base, bad));
  bad = Pose(std::nan(""), 2.0, 0.1, 0.3);
  EXPECT_FALSE(anchor.Correct(base, bad));
  const PoseEstimate out = anchor.Apply(base, 0.01);
  EXPECT_LT((out.p_WB - base.p_WB).norm(), kExact);
}

TEST(OdometryAnchorTest, ResetForgetsTheCorrection) {
  OdometryAnchor anchor(0.01);
  const PoseEstimate base = Pose(0.0, 0.0, 0.1, 0.0);
  ASSERT_TRUE(anchor.Correct(base, Pose(1.0, 1.0, 0.1, 0.5)));
  anchor.Apply(base, 1.0);
  EXPECT_GT(anchor.correction().d.norm(), 0.5);
  anchor.Reset();
  EXPECT_EQ(anchor.correction().d.norm(), 0.0);
  EXPECT_EQ(anchor.target().dyaw, 0.0);
}

// After Relink the next fix is linked, not followed: the target stays where it was, and the
// fixes after it move the pose by the estimator's own motion since that fix (turned by the
// link's yaw), not to where the estimator says it is.
TEST(OdometryAnchorTest, AfterRelinkOnlyTheFixesMotionCorrects) {
  OdometryAnchor anchor(0.5);
  // A first correction: the truth was 0.2 m to the left of the base.
  ASSERT_TRUE(anchor.Correct(Pose(1.0, 0.0, 0.1, 0.0), Pose(1.0, 0.2, 0.1, 0.0)));
  const PlanarCorrection before = anchor.target();
  anchor.Relink();
  // Blind, the estimator ran off: it says (5, -3) heading 1 rad where the base says (2, 0).
  const PoseEstimate base1 = Pose(2.0, 0.0, 0.1, 0.0);
  ASSERT_TRUE(anchor.Correct(base1, Pose(5.0, -3.0, 0.1, 1.0)));
  EXPECT_LT((anchor.target().d - before.d).norm(), kExact);
  EXPECT_NEAR(anchor.target().dyaw, before.dyaw, kExact);
  // Then it moves 1 m along its own heading and turns 0.1 rad, while the base moves 1 m along
  // x without turning: the fused pose is the linked one, (2, 0.2) heading 0, advanced by that.
  const PoseEstimate base2 = Pose(3.0, 0.0, 0.1, 0.0);
  ASSERT_TRUE(anchor.Correct(base2, Pose(5.0 + std::cos(1.0), -3.0 + std::sin(1.0), 0.1, 1.1)));
  const PoseEstimate fused = ApplyCorrection(anchor.target(), base2);
  EXPECT_NEAR(fused.p_WB.x(), 3.0, 1e-12);
  EXPECT_NEAR(fused.p_WB.y(), 0.2, 1e-12);
  EXPECT_NEAR(fused.yaw, 0.1, 1e-12);
  // Reset forgets the link: a fix is followed to where it says again.
  anchor.Reset();
  ASSERT_TRUE(anchor.Correct(base2, Pose(5.0, -3.0, 0.1, 1.0)));
  const PoseEstimate followed = ApplyCorrection(anchor.target(), base2);
  EXPECT_NEAR(followed.p_WB.x(), 5.0, 1e-12);
  EXPECT_NEAR(followed.p_WB.y(), -3.0, 1e-12);
  EXPECT_NEAR(followed.yaw, 1.0, 1e-12);
}

// A velocity of the estimator's frame, moved into the base's frame, moves the fused pose as the
// estimator says: by itself while the fixes are followed, and turned by the link after a relink.
TEST(OdometryAnchorTest, AFixFramesVectorMovesTheFusedPoseAsTheFixesSay) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  std::uniform_real_distribution<double> a(-kPi, kPi);
  for (int i = 0; i < 100; ++i) {
    OdometryAnchor anchor(0.5);
    const PoseEstimate base = Pose(u(rng), u(rng), 0.1 * u(rng), a(rng));
    ASSERT_TRUE(anchor.Correct(base, Pose(u(rng), u(rng), 0.1 * u(rng), a(rng))));
    const Vec3 v(u(rng), u(rng), 0.1 * u(rng));
    PoseEstimate moved = base;
    moved.p_WB += anchor.FixToBase(v);
    const Vec3 fused_step =
        ApplyCorrection(anchor.target(), moved).p_WB - ApplyCorrection(anchor.target(), base).p_WB;
    EXPECT_LT((fused_step - v).norm(), 1e-9);
  }
  // The relinked case of AfterRelinkOnlyTheFixesMotionCorrects: the estimator heads 1 rad where
  // the fused pose heads 0, so a step along the estimator's heading is a step along x.
  OdometryAnchor anchor(0.5);
  ASSERT_TRUE(anchor.Correct(Pose(1.0, 0.0, 0.1, 0.0), Pose(1.0, 0.2, 0.1, 0.0)));
  anchor.Relink();
  const PoseEstimate base = Pose(2.0, 0.0, 0.1, 0.0);
  ASSERT_TRUE(anchor.Correct(base, Pose(5.0, -3.0, 0.1, 1.0)));
  PoseEstimate moved = base;
  moved.p_WB += anchor.FixToBase(Vec3(std::cos(1.0), std::sin(1.0), 0.0));
  const Vec3 step =
      ApplyCorrection(anchor.target(), moved).p_WB - ApplyCorrection(anchor.target(), base).p_WB;
  EXPECT_LT((step - Vec3(1.0, 0.0, 0.0)).norm(), 1e-12);
}

}  // namespace
}  // namespace weaver::estimation
