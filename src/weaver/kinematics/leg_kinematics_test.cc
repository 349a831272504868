#include "weaver/kinematics/leg_kinematics.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

namespace weaver::kinematics {
namespace {

// Central differences with h = 1e-6 rad: truncation ~h^2 * 0.5 m = 5e-13 m, rounding
// ~1e-16 m / h = 1e-10 m/rad; 1e-7 leaves a wide margin yet catches any wrong column.
constexpr double kFiniteDifferenceStep = 1e-6;
constexpr double kFiniteDifferenceTolerance = 1e-7;
// Products of a few O(1) matrices with O(1) vectors: a few hundred ulps.
constexpr double kLinearAlgebraTolerance = 1e-10;
constexpr int kRandomSamples = 2000;

model::LegGeometry DefaultLeg() { return model::RobotModel{model::RobotConfig{}}.leg_geometry(); }

Vec5 RandomJoints(const model::LegGeometry& leg, std::mt19937& rng) {
  Vec5 q;
  for (int i = 0; i < kJointsPerLeg; ++i) {
    const model::JointLimit& limit = leg.limits[static_cast<std::size_t>(i)];
    q[i] = std::uniform_real_distribution<double>(limit.min, limit.max)(rng);
  }
  return q;
}

// Angular velocity (in L) that turns R_minus into R_plus in time 2h.
Vec3 AngularRate(const Mat3& R_plus, const Mat3& R_minus, double h) {
  const Eigen::AngleAxisd aa(R_plus * R_minus.transpose());
  return aa.axis() * aa.angle() / (2.0 * h);
}

TEST(ForwardKinematicsTest, ZeroPosePointsStraightOut) {
  const model::LegGeometry leg = DefaultLeg();
  const Pose3 X_LF = ForwardKinematics(leg, Vec5::Zero());
  const double reach = leg.coxa + leg.coxa_t + leg.femur + leg.tibia + leg.tarsus;
  EXPECT_TRUE(X_LF.translation().isApprox(Vec3(reach, 0, 0), kLinearAlgebraTolerance));
  EXPECT_TRUE(X_LF.linear().isIdentity(kLinearAlgebraTolerance));
}

TEST(ForwardKinematicsTest, PositivePitchTurnsLinksDown) {
  model::LegGeometry leg = DefaultLeg();
  Vec5 q = Vec5::Zero();
  q[4] = kPi / 2;  // tarsus straight down
  const Vec3 p = FootPosition(leg, q);
  EXPECT_NEAR(p.x(), leg.coxa + leg.coxa_t + leg.femur + leg.tibia, kLinearAlgebraTolerance);
  EXPECT_NEAR(p.z(), -leg.tarsus, kLinearAlgebraTolerance);
  // Foot frame x points along the tarsus, i.e. down.
  const Pose3 X_LF = ForwardKinematics(leg, q);
  EXPECT_TRUE(X_LF.linear().col(0).isApprox(-Vec3::UnitZ(), kLinearAlgebraTolerance));
  // Positive coxa yaw turns the leg towards +y_L.
  q = Vec5::Zero();
  q[0] = kPi / 2;
  EXPECT_GT(FootPosition(leg, q).y(), 0.0);
  // Positive coxa_t roll (about +x_L) swings a foot hanging below the coxa link towards +y_L.
  q = Vec5::Zero();
  q[1] = 0.3;
  q[2] = 0.5;
  const Vec3 p_rolled = FootPosition(leg, q);
  EXPECT_LT(p_rolled.z(), 0.0);
  EXPECT_GT(p_rolled.y(), 0.0);
}

TEST(ForwardKinematicsTest, PoseMatchesFootPositionAndIsARotation) {
  const model::LegGeometry leg = DefaultLeg();
  std::mt19937 rng(11);
  for (int n = 0; n < 200; ++n) {
    const Vec5 q = RandomJoints(leg, rng);
    const Pose3 X_LF = ForwardKinematics(leg, q);
    EXPECT_TRUE(X_LF.translation().isApprox(FootPosition(leg, q), kLinearAlgebraTolerance));
    const Mat3 R = X_LF.linear();
    EXPECT_TRUE((R * R.transpose()).isIdentity(kLinearAlgebraTolerance));
    EXPECT_NEAR(R.determinant(), 1.0, kLinearAlgebraTolerance);
    // x_F runs along the tarsus: the wrist lies one tarsus length back along -x_F.
    model::LegGeometry no_tarsus = leg;
    no_tarsus.tarsus = 0.0;
    const Vec3 p_wrist = FootPosition(no_tarsus, q);
    EXPECT_TRUE(
        (X_LF.translation() - leg.tarsus * R.col(0)).isApprox(p_wrist, kLinearAlgebraTolerance));
  }
}

TEST(FootJacobianTest, MatchesCentralFiniteDifferences) {
  const model::LegGeometry leg = DefaultLeg();
  std::mt19937 rng(12);
  const double h = kFiniteDifferenceStep;
  for (int n = 0; n < 500; ++n) {
    const Vec5 q = RandomJoints(leg, rng);
    Vec3 p_LF;
    const Mat65 J = FootJacobian(leg, q, &p_LF);
    EXPECT_LT((p_LF - FootPosition(leg, q)).norm(), 1e-15);
    for (int i = 0; i < kJointsPerLeg; ++i) {
      Vec5 q_plus = q, q_minus = q;
      q_plus[i] += h;
      q_minus[i] -= h;
      const Pose3 X_plus = ForwardKinematics(leg, q_plus);
      const Pose3 X_minus = ForwardKinematics(leg, q_minus);
      const Vec3 v_fd = (X_plus.translation() - X_minus.translation()) / (2.0 * h);
      const Vec3 w_fd = AngularRate(X_plus.linear(), X_minus.linear(), h);
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(J(r, i), v_fd[r], kFiniteDifferenceTolerance) << "joint " << i;
        EXPECT_NEAR(J(3 + r, i), w_fd[r], kFiniteDifferenceTolerance) << "joint " << i;
      }
    }
  }
}

TEST(WrenchMapTest, PowerDualityAndTwist) {
  const model::LegGeometry leg = DefaultLeg();
  std::mt19937 rng(13);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int n = 0; n < kRandomSamples; ++n) {
    const Vec5 q = RandomJoints(leg, rng);
    const Mat65 J = FootJacobian(leg, q);
    Vec6 wrench;
    Vec5 qdot;
    for (int i = 0; i < 6; ++i) wrench[i] = 10.0 * normal(rng);
    for (int i = 0; i < 5; ++i) qdot[i] = normal(rng);
    const Vec5 tau = TorquesFromWrench(J, wrench);
    const Vec6 twist = TwistFromJointRates(J, qdot);
    // Virtual power is the same in joint and Cartesian space.
    EXPECT_NEAR(tau.dot(qdot), wrench.dot(twist), kLinearAlgebraTolerance * 100.0);
  }
}

TEST(WrenchMapTest, WrenchFromTorquesIsAnExactMinimumNormPreimage) {
  const model::LegGeometry leg = DefaultLeg();
  std::mt19937 rng(14);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int n = 0; n < kRandomSamples; ++n) {
    Vec5 q = RandomJoints(leg, rng);
    q[3] = std::max(q[3], 0.05);  // keep away from the stretched-knee singularity
    const Mat65 J = FootJacobian(leg, q);
    Vec5 tau;
    for (int i = 0; i < 5; ++i) tau[i] = normal(rng);
    const Vec6 wrench = WrenchFromTorques(J, tau);
    EXPECT_TRUE(wrench.allFinite());
    EXPECT_LT((J.transpose() * wrench - tau).norm(), 1e-9);
    // Minimum norm: the wrench lies in the range of J (orthogonal to J^T's null space).
    Eigen::JacobiSVD<Mat65> svd(J, Eigen::ComputeFullU);
    EXPECT_NEAR(svd.matrixU().col(5).dot(wrench), 0.0, 1e-9);
  }
}

TEST(WrenchMapTest, FootForceFromTorquesRecoversPointContactForce) {
  const model::LegGeometry leg = DefaultLeg();
  std::mt19937 rng(15);
  std::normal_distribution<double> normal(0.0, 20.0);
  for (int n = 0; n < kRandomSamples; ++n) {
    Vec5 q = RandomJoints(leg, rng);
    q[3] = std::max(q[3], 0.05);
    const Mat65 J = FootJacobian(leg, q);
    const Vec3 f(normal(rng), normal(rng), normal(rng));
    const Vec5 tau = J.topRows<3>().transpose() * f;
    EXPECT_LT((FootForceFromTorques(J, tau) - f).norm(), 1e-8 * (1.0 + f.norm()));
  }
}

// The fast (Cholesky) and the careful (truncated pseudo-inverse) paths both give the least-
// squares force, from well-conditioned poses to nearly stretched ones, where the switch lies.
// (Closer to stretched than a 1e-4 rad knee the pseudo-inverse truncates by design.)
TEST(WrenchMapTest, FootForceIsTheLeastSquaresSolutionAcrossConditioning) {
  const model::LegGeometry leg = DefaultLeg();
  std::mt19937 rng(16);
  std::normal_distribution<double> normal(0.0, 2.0);
  for (double knee : {0.8, 0.1, 1e-2, 1e-3, 1e-4}) {
    for (int n = 0; n < 20; ++n) {
      Vec5 q = RandomJoints(leg, rng);
      q[2] = 0.0;
      q[3] = knee;
      q[4] = 0.0;
      const Mat35 J_v = FootJacobian(leg, q).topRows<3>();
      const Vec5 tau(normal(rng), normal(rng), normal(rng), normal(rng), normal(rng));
      const Vec3 f = FootForceFromTorques(FootJacobian(leg, q), tau);
      const Eigen::Matrix<double, 5, 3> A = J_v.transpose();
      const Vec3 f_svd = A.jacobiSvd(Eigen::ComputeFullU | Eigen::ComputeFullV).solve(tau);
      ASSERT_TRUE(f.allFinite());
      // Least squares: no smaller residual exists (rounding scales with the conditioning).
      EXPECT_LE((A * f - tau).norm(), (A * f_svd - tau).norm() + 1e-9 * (1.0 + tau.norm()))
          << "knee " << knee;
    }
  }
}

TEST(WrenchMapTest, SingularConfigurationsStayFinite) {
  const model::LegGeometry leg = DefaultLeg();
  // Fully stretched: femur, tibia and tarsus in line.
  const Mat65 J = FootJacobian(leg, Vec5::Zero());
  const Vec5 tau(0.1, -0.2, 0.3, 0.4, -0.5);
  const Vec6 wrench = WrenchFromTorques(J, tau);
  const Vec3 f = FootForceFromTorques(J, tau);
  EXPECT_TRUE(wrench.allFinite());
  EXPECT_TRUE(f.allFinite());
  // Least squares: the residual is orthogonal to the range of J^T.
  const Vec5 residual = J.transpose() * wrench - tau;
  EXPECT_LT((J * residual).norm(), 1e-9);
  EXPECT_TRUE(WrenchFromTorques(Mat65::Zero(), tau).isZero());
}

TEST(ManipulabilityTest, MatchesIndependentSvdAndEquation2) {
  const model::LegGeometry leg = DefaultLeg();
  std::mt19937 rng(16);
  for (int n = 0; n < kRandomSamples; ++n) {
    const Vec5 q = RandomJoints(leg, rng);
    const Mat65 J = FootJacobian(leg, q);
    const Manipulability m = ComputeManipulability(J);
    const Mat35 J_v = J.topRows<3>();
    Eigen::JacobiSVD<Mat35> svd(J_v, Eigen::ComputeFullU);
    const Vec3 sigma = svd.singularValues();
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.singular_values[i], sigma[i], 1e-9);
    EXPECT_NEAR(m.volume, 4.0 / 3.0 * kPi * sigma.prod(), 1e-12);
    // Axes form a right-handed orthonormal frame and are singular directions.
    EXPECT_TRUE((m.axes.transpose() * m.axes).isIdentity(1e-9));
    EXPECT_NEAR(m.axes.determinant(), 1.0, 1e-9);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR((J_v.transpose() * m.axes.col(i)).norm(), m.singular_values[i], 1e-9);
    }
    // Strongest force direction = the smallest velocity singular direction (if distinct).
    if (sigma[1] - sigma[2] > 1e-3) {
      EXPECT_NEAR(std::abs(m.strongest_force_axis().dot(svd.matrixU().col(2))), 1.0, 1e-6);
    }
  }
}

TEST(ManipulabilityTest, StretchedLegHasZeroVolume) {
  const model::LegGeometry leg = DefaultLeg();
  Vec5 q = Vec5::Zero();
  q[0] = 0.4;
  const Manipulability m = ComputeManipulability(FootJacobian(leg, q));
  // Along the stretched leg no joint moves the foot, so sigma_3 = 0.
  EXPECT_NEAR(m.singular_values[2], 0.0, 1e-7);
  // The sigma_3 tolerance carried into the volume (it scales with the link lengths).
  EXPECT_NEAR(m.volume, 0.0, 4.0 / 3.0 * kPi * m.singular_values[0] * m.singular_values[1] * 1e-7);
  const Vec3 along_leg(std::cos(0.4), std::sin(0.4), 0.0);
  EXPECT_NEAR(std::abs(m.strongest_force_axis().dot(along_leg)), 1.0, 1e-9);
}

TEST(HelpersTest, FootOrientationOfAndWithinLimits) {
  const model::LegGeometry leg = DefaultLeg();
  const Vec5 q(0.1, 0.2, 0.3, 0.4, 0.5);
  const FootOrientation o = FootOrientationOf(q);
  EXPECT_DOUBLE_EQ(o.beta, 0.2);
  EXPECT_DOUBLE_EQ(o.delta, 1.2);
  EXPECT_TRUE(WithinLimits(leg, q));
  Vec5 bad = q;
  bad[3] = leg.limits[3].min - 0.01;
  EXPECT_FALSE(WithinLimits(leg, bad));
  bad[3] = std::nan("");
  EXPECT_FALSE(WithinLimits(leg, bad));
}

}  // namespace
}  // namespace weaver::kinematics
