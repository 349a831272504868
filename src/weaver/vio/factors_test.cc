#include "weaver/vio/factors.h"

#include <gtest/gtest.h>

#include <vector>

#include "weaver/vio/marginalization.h"
#include "weaver/vio/so3.h"

namespace weaver::vio {
namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::vector<double> MakePose(const Vec3& p, const Vec3& phi) {
  const Eigen::Quaterniond q(ExpSO3(phi));
  return {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()};
}

/// Tangent Jacobians of `cost` (analytic, through the manifold) and by central differences
/// along the manifold; returns the largest difference relative to the Jacobian's norm.
double TangentJacobianError(const ceres::CostFunction& cost, std::vector<std::vector<double>> x) {
  const PoseManifold manifold;
  const int rows = cost.num_residuals();
  std::vector<double*> ptrs;
  for (auto& b : x) ptrs.push_back(b.data());
  std::vector<RowMajor> J(x.size());
  std::vector<double*> jp;
  for (std::size_t k = 0; k < x.size(); ++k) {
    J[k].resize(rows, static_cast<int>(x[k].size()));
    jp.push_back(J[k].data());
  }
  Eigen::VectorXd r(rows);
  EXPECT_TRUE(cost.Evaluate(ptrs.data(), r.data(), jp.data()));
  double worst = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const bool pose = x[k].size() == kPoseSize;
    const int n = pose ? 6 : static_cast<int>(x[k].size());
    Eigen::MatrixXd J_tan = J[k];
    if (pose) {
      Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
      manifold.PlusJacobian(x[k].data(), P.data());
      J_tan = J[k] * P;
    }
    Eigen::MatrixXd J_num(rows, n);
    const double eps = 1e-6;
    for (int i = 0; i < n; ++i) {
      std::vector<double> saved = x[k];
      Eigen::VectorXd rp(rows), rm(rows);
      for (double sign : {1.0, -1.0}) {
        Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
        delta[i] = sign * eps;
        if (pose) {
          manifold.Plus(saved.data(), delta.data(), x[k].data());
        } else {
          for (int j = 0; j < n; ++j)
            x[k][static_cast<std::size_t>(j)] = saved[static_cast<std::size_t>(j)] + delta[j];
        }
        EXPECT_TRUE(cost.Evaluate(ptrs.data(), (sign > 0 ? rp : rm).data(), nullptr));
      }
      x[k] = saved;
      J_num.col(i) = (rp - rm) / (2 * eps);
    }
    worst = std::max(worst, (J_tan - J_num).norm() / std::max(1.0, J_num.norm()));
  }
  return worst;
}

/// Central differences of smooth factors at eps = 1e-6: truncation ~ eps^2, round-off
/// ~ 1e-16 / eps; both well under this.
constexpr double kJacobianTol = 1e-6;

StereoGeometry TestGeometry() {
  StereoRig rig;
  rig.X_BC.linear() = ExpSO3(Vec3(-1.4, 0.1, -1.5));
  rig.X_BC.translation() = Vec3(0.12, 0.01, 0.05);
  return MakeStereoGeometry(rig, Vec3(0.05, 0.0, 0.03));
}

TEST(PoseManifold, PlusMinusRoundTrip) {
  const PoseManifold m;
  const std::vector<double> x = MakePose(Vec3(1, 2, 3), Vec3(0.3, -0.2, 0.9));
  const double delta[6] = {0.1, -0.2, 0.3, 0.05, -0.04, 0.02};
  double y[7], back[6];
  m.Plus(x.data(), delta, y);
  m.Minus(y, x.data(), back);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(back[k], delta[k], 1e-12);
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> P;
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> M;
  m.PlusJacobian(x.data(), P.data());
  m.MinusJacobian(x.data(), M.data());
  EXPECT_LT((M * P - Eigen::Matrix<double, 6, 6>::Identity()).norm(), 1e-12);
}

TEST(StereoReprojectionFactor, JacobiansMatchFiniteDifferences) {
  const StereoGeometry g = TestGeometry();
  const std::vector<double> pose = MakePose(Vec3(0.5, -0.2, 0.25), Vec3(0.02, -0.03, 0.4));
  // A point 3 m in front of the camera.
  const Eigen::Map<const Eigen::Quaterniond> q(pose.data() + 3);
  const Vec3 p_W = Vec3(pose[0], pose[1], pose[2]) + q * (g.p_IC + g.R_IC * Vec3(0.4, -0.3, 3.0));
  const StereoReprojectionFactor<3> f3(&g, Vec3(180.0, 100.0, 170.0), 0.7);
  const StereoReprojectionFactor<2> f2(&g, Vec2(180.0, 100.0), 0.7);
  const std::vector<double> point = {p_W.x(), p_W.y(), p_W.z()};
  EXPECT_LT(TangentJacobianError(f3, {pose, point}), kJacobianTol);
  EXPECT_LT(TangentJacobianError(f2, {pose, point}), kJacobianTol);
}

TEST(StereoReprojectionFactor, TriangulatedPointReprojectsExactly) {
  const StereoGeometry g = TestGeometry();
  const std::vector<double> pose = MakePose(Vec3(0.5, -0.2, 0.25), Vec3(0.02, -0.03, 0.4));
  const Vec2 uv(201.0, 87.5);
  const double d = 12.0;
  const Eigen::Map<const Eigen::Quaterniond> q(pose.data() + 3);
  const Vec3 p_W =
      Vec3(pose[0], pose[1], pose[2]) + q * (g.p_IC + g.R_IC * TriangulateStereo(g, uv, d));
  const StereoReprojectionFactor<3> f(&g, Vec3(uv.x(), uv.y(), uv.x() - d), 1.0);
  const double* params[2] = {pose.data(), p_W.data()};
  double r[3];
  ASSERT_TRUE(f.Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-9);
  // Behind the camera: evaluation fails instead of returning a meaningless residual.
  const Vec3 behind = Vec3(pose[0], pose[1], pose[2]) + q * (g.p_IC - g.R_IC * Vec3(0.0, 0.0, 1.0));
  const double* params_behind[2] = {pose.data(), behind.data()};
  EXPECT_FALSE(f.Evaluate(params_behind, r, nullptr));
}

TEST(ImuFactor, ZeroAtPredictionAndJacobians) {
  ImuPreintegration pre(ImuNoise{}, Vec3(0.001, 0.002, -0.001), Vec3(0.01, 0.0, 0.02));
  for (int k = 0; k < 10; ++k) {
    pre.Integrate(Vec3(0.1, -0.2, 0.3 + 0.01 * k), Vec3(0.2, 0.1, 9.9 - 0.02 * k), 0.01);
  }
  ImuState si;
  si.R_WI = ExpSO3(Vec3(0.1, 0.05, 1.2));
  si.p_WI = Vec3(1.0, 2.0, 0.2);
  si.v_WI = Vec3(0.3, 0.1, 0.0);
  si.gyro_bias = Vec3(0.002, 0.001, 0.0);
  si.accel_bias = Vec3(0.0, 0.01, 0.03);
  const ImuState sj = pre.Predict(si);
  const auto pose_of = [](const ImuState& s) { return MakePose(s.p_WI, LogSO3(s.R_WI)); };
  const auto sb_of = [](const ImuState& s) {
    return std::vector<double>{s.v_WI.x(),       s.v_WI.y(),       s.v_WI.z(),
                               s.gyro_bias.x(),  s.gyro_bias.y(),  s.gyro_bias.z(),
                               s.accel_bias.x(), s.accel_bias.y(), s.accel_bias.z()};
  };
  std::unique_ptr<ceres::CostFunction> cost(ImuFactor::Create(pre));
  std::vector<std::vector<double>> x = {pose_of(si), sb_of(si), pose_of(sj), sb_of(sj)};
  std::vector<const double*> ptrs;
  for (auto& b : x) ptrs.push_back(b.data());
  Eigen::Matrix<double, 15, 1> r;
  ASSERT_TRUE(cost->Evaluate(ptrs.data(), r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-6);  // whitened: sqrt(info) ~ 1e4, so 1e-10 in the raw residual
  EXPECT_LT(TangentJacobianError(*cost, x), kJacobianTol);
}

TEST(LegVelocityFactor, ResidualInImuFrame) {
  std::unique_ptr<ceres::CostFunction> cost(LegVelocityFactor::Create(Vec3(0.3, 0.0, 0.0), 0.1));
  const std::vector<double> pose = MakePose(Vec3::Zero(), Vec3(0.0, 0.0, kPi / 2));
  const std::vector<double> sb = {0.0, 0.3, 0.0, 0, 0, 0, 0, 0, 0};  // along y_W = x_I
  const std::vector<double> no_bias = {0.0, 0.0, 0.0};
  const double* params[3] = {pose.data(), sb.data(), no_bias.data()};
  double r[3];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-12);
  EXPECT_LT(TangentJacobianError(*cost, {pose, sb, no_bias}), kJacobianTol);
  std::unique_ptr<ceres::CostFunction> unbiased(
      LegVelocityFactor::CreateUnbiased(Vec3(0.3, 0.0, 0.0), 0.1));
  ASSERT_TRUE(unbiased->Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-12);
  EXPECT_LT(TangentJacobianError(*unbiased, {pose, sb}), kJacobianTol);
}

// Legs that over-read by b_L: the true velocity plus that bias explains the measurement.
TEST(LegVelocityFactor, TheBiasIsWhatTheLegsAddInImuAxes) {
  std::unique_ptr<ceres::CostFunction> cost(LegVelocityFactor::Create(Vec3(0.32, 0.0, 0.0), 0.1));
  const std::vector<double> pose = MakePose(Vec3::Zero(), Vec3(0.0, 0.0, kPi / 2));
  const std::vector<double> sb = {0.0, 0.3, 0.0, 0, 0, 0, 0, 0, 0};
  const std::vector<double> bias = {0.02, 0.0, 0.0};  // along x_I
  const double* params[3] = {pose.data(), sb.data(), bias.data()};
  double r[3];
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0.0, 1e-12);
  const std::vector<double> wrong_axis = {0.0, 0.02, 0.0};  // along y_I = -x_W
  params[2] = wrong_axis.data();
  ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], -0.2, 1e-12);
  EXPECT_NEAR(r[1], 0.2, 1e-12);
  EXPECT_LT(TangentJacobianError(*cost, {pose, sb, bias}), kJacobianTol);
}

// A keyframe 60 ms after the legs' instant, or 60 ms before it: the IMU carries the
// keyframe's velocity to that instant (Forster eq 33 read both ways), so the factor is zero at
// the true states whichever comes first.
TEST(LegVelocityFactor, CarriesTheKeyframesVelocityToTheLegsInstant) {
  ImuPreintegration pre(ImuNoise{}, Vec3::Zero(), Vec3::Zero());
  for (int k = 0; k < 12; ++k) {  // 12 x 5 ms, turning and accelerating
    pre.Integrate(Vec3(0.2, -0.4, 0.9 + 0.05 * k), Vec3(1.5 - 0.2 * k, 0.6, kGravity + 0.8), 0.005);
  }
  ImuState a;
  a.R_WI = ExpSO3(Vec3(0.1, -0.2, 0.7));
  a.v_WI = Vec3(0.25, -0.05, 0.02);
  const ImuState b = pre.Predict(a);
  const Vec3 v_a_I = a.R_WI.transpose() * a.v_WI;
  const Vec3 v_b_I = b.R_WI.transpose() * b.v_WI;
  ASSERT_GT((v_b_I - v_a_I).norm(), 0.05);  // the shift matters
  const auto pose_of = [](const ImuState& s) {
    const Eigen::Quaterniond q(s.R_WI);
    return std::vector<double>{0.0, 0.0, 0.0, q.x(), q.y(), q.z(), q.w()};
  };
  const auto sb_of = [](const ImuState& s) {
    return std::vector<double>{s.v_WI.x(), s.v_WI.y(), s.v_WI.z(), 0, 0, 0, 0, 0, 0};
  };
  // Legs at a, keyframe at b; then keyframe at a, legs at b.
  const struct {
    const ImuState& keyframe;
    Vec3 legs;
    bool legs_first;
  } cases[] = {{b, v_a_I, true}, {a, v_b_I, false}};
  for (const auto& c : cases) {
    std::unique_ptr<ceres::CostFunction> cost(LegVelocityFactor::CreateUnbiased(
        c.legs, 0.01, VelocityShift::FromPreintegration(pre, c.legs_first)));
    const std::vector<double> pose = pose_of(c.keyframe), sb = sb_of(c.keyframe);
    const double* params[2] = {pose.data(), sb.data()};
    double r[3];
    ASSERT_TRUE(cost->Evaluate(params, r, nullptr));
    for (double v : r) EXPECT_NEAR(v, 0.0, 1e-9);
    EXPECT_LT(TangentJacobianError(*cost, {pose, sb}), kJacobianTol);
    // Without the shift the same states leave the difference.
    std::unique_ptr<ceres::CostFunction> unshifted(LegVelocityFactor::CreateUnbiased(c.legs, 0.01));
    ASSERT_TRUE(unshifted->Evaluate(params, r, nullptr));
    EXPECT_GT(0.01 * Eigen::Map<Vec3>(r).norm(), 0.05);
  }
}

TEST(LegBiasWalkFactor, WhitenedByTheWalkOverTheInterval) {
  const LegBiasWalkFactor f(0.01, 0.25);  // std of the step: 0.01 * 0.5 = 0.005 m/s
  const std::vector<double> b0 = {0.01, -0.02, 0.0};
  const std::vector<double> b1 = {0.015, -0.02, 0.01};
  const double* params[2] = {b0.data(), b1.data()};
  double r[3];
  ASSERT_TRUE(f.Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  EXPECT_NEAR(r[1], 0.0, 1e-12);
  EXPECT_NEAR(r[2], 2.0, 1e-12);
  EXPECT_LT(TangentJacobianError(f, {b0, b1}), kJacobianTol);
}

TEST(LinearPriorFactor, JacobiansMatchFiniteDifferences) {
  const std::vector<double> x0 = MakePose(Vec3(1, 0, 0), Vec3(0.1, 0.2, 0.3));
  const std::vector<double> v0 = {1.0, 2.0};
  Eigen::MatrixXd J = Eigen::MatrixXd::Random(5, 8);
  Eigen::VectorXd r0 = Eigen::VectorXd::Random(5);
  const LinearPriorFactor f({{BlockKind::kPose, 7, x0}, {BlockKind::kVector, 2, v0}}, J, r0);
  const std::vector<double> x = MakePose(Vec3(1.1, -0.1, 0.05), Vec3(0.3, 0.1, 0.2));
  EXPECT_LT(TangentJacobianError(f, {x, {1.5, 1.0}}), kJacobianTol);
  // At x0 the residual is r0.
  const double* params[2] = {x0.data(), v0.data()};
  Eigen::VectorXd r(5);
  ASSERT_TRUE(f.Evaluate(params, r.data(), nullptr));
  EXPECT_LT((r - r0).norm(), 1e-12);
}

// Marginalising x1 out of a chain x0 - x1 - x2 of scalar factors equals the Schur complement
// computed by hand, and the prior reproduces it.
TEST(Marginalizer, SchurComplementOfAChain) {
  // Residuals (x1 - x0 - 1)/s, (x2 - x1 - 1)/s, x1 / t on three 1-vectors.
  struct Diff : ceres::SizedCostFunction<1, 1, 1> {
    bool Evaluate(double const* const* p, double* r, double** J) const override {
      r[0] = (p[1][0] - p[0][0] - 1.0) / 0.5;
      if (J != nullptr) {
        if (J[0] != nullptr) J[0][0] = -2.0;
        if (J[1] != nullptr) J[1][0] = 2.0;
      }
      return true;
    }
  };
  struct Abs : ceres::SizedCostFunction<1, 1> {
    bool Evaluate(double const* const* p, double* r, double** J) const override {
      r[0] = p[0][0] / 0.25;
      if (J != nullptr && J[0] != nullptr) J[0][0] = 4.0;
      return true;
    }
  };
  double x0 = 0.1, x1 = 1.2, x2 = 1.9;
  const Diff d;
  const Abs a;
  Marginalizer m;
  m.AddBlock(&x1, BlockKind::kVector, 1, true);
  m.AddFactor({&d, nullptr, {&x0, &x1}});
  m.AddFactor({&d, nullptr, {&x1, &x2}});
  m.AddFactor({&a, nullptr, {&x1}});
  const MarginalPrior prior = m.Marginalize();
  ASSERT_NE(prior.factor, nullptr);
  ASSERT_EQ(prior.blocks.size(), 2u);
  // By hand: H over (x1, x0, x2), b = J^T r.
  Eigen::Matrix3d H;
  H << 4 + 4 + 16, -4, -4, -4, 4, 0, -4, 0, 4;
  const double r01 = (x1 - x0 - 1) * 2, r12 = (x2 - x1 - 1) * 2, ra = x1 * 4;
  const Vec3 b(2 * r01 - 2 * r12 + 4 * ra, -2 * r01, 2 * r12);
  const Eigen::Matrix2d H_star =
      H.bottomRightCorner<2, 2>() - H.bottomLeftCorner<2, 1>() * H.topRightCorner<1, 2>() / H(0, 0);
  const Eigen::Vector2d b_star = b.tail<2>() - H.bottomLeftCorner<2, 1>() * b(0) / H(0, 0);
  const Eigen::MatrixXd& J = prior.factor->J();
  EXPECT_LT((J.transpose() * J - H_star).norm(), 1e-9);
  EXPECT_LT((J.transpose() * prior.factor->r0() - b_star).norm(), 1e-9);
}

}  // namespace
}  // namespace weaver::vio
