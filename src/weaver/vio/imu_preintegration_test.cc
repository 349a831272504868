#include "weaver/vio/imu_preintegration.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <limits>
#include <random>
#include <vector>

#include "weaver/vio/so3.h"

namespace weaver::vio {
namespace {

/// Round-off level of the closed-form comparison (50 steps of 3x3 products).
constexpr double kRoundOff = 1e-10;

struct Sample {
  Vec3 omega;
  Vec3 f;
};

std::vector<Sample> RandomSamples(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Sample> out;
  for (int k = 0; k < n; ++k) {
    out.push_back({Vec3(0.3 * g(rng), 0.3 * g(rng), 0.5 + 0.3 * g(rng)),
                   Vec3(g(rng), g(rng), kGravity + g(rng))});
  }
  return out;
}

ImuPreintegration Integrate(const std::vector<Sample>& samples, double dt, const Vec3& bg,
                            const Vec3& ba) {
  ImuPreintegration pre(ImuNoise{}, bg, ba);
  for (const Sample& s : samples) pre.Integrate(s.omega, s.f, dt);
  return pre;
}

/// int_0^T w(s) Exp(omega s) ds by composite Simpson with many intervals (independent of the
/// closed form in the implementation).
Mat3 SimpsonExp(const Vec3& omega, double T, bool weighted) {
  constexpr int kN = 2000;
  const double h = T / kN;
  Mat3 sum = Mat3::Zero();
  for (int i = 0; i <= kN; ++i) {
    const double s = i * h;
    const double w = (i == 0 || i == kN) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    sum += w * (weighted ? (T - s) : 1.0) * ExpSO3(omega * s);
  }
  return sum * h / 3.0;
}

// (a) Constant rate and specific force: the increments have a closed form
// dR = Exp(w T), dv = int Exp(w s) ds a, dp = int (T - s) Exp(w s) ds a.
TEST(ImuPreintegration, ConstantRatesMatchClosedForm) {
  const Vec3 omega(0.4, -0.7, 1.1);
  const Vec3 f(0.8, -0.3, 9.5);
  const double dt = 0.01;
  const int n = 50;
  const ImuPreintegration pre =
      Integrate(std::vector<Sample>(n, {omega, f}), dt, Vec3::Zero(), Vec3::Zero());
  const double T = n * dt;
  EXPECT_NEAR(pre.dt(), T, 1e-12);
  EXPECT_LT((pre.delta_R() - ExpSO3(omega * T)).norm(), kRoundOff);
  // Simpson with 2000 intervals: error ~ (T/2000)^4 |omega|^4, far below 1e-9.
  EXPECT_LT((pre.delta_v() - SimpsonExp(omega, T, false) * f).norm(), 1e-9);
  EXPECT_LT((pre.delta_p() - SimpsonExp(omega, T, true) * f).norm(), 1e-9);
}

// (a') Varying samples: Predict against integrating R, v, p in W with small Euler sub-steps of
// the same zero-order-hold signal.
TEST(ImuPreintegration, PredictMatchesFineDirectIntegration) {
  const std::vector<Sample> samples = RandomSamples(30, 3);
  const double dt = 0.01;
  const Vec3 bg(0.01, -0.02, 0.005), ba(0.05, 0.02, -0.03);
  const ImuPreintegration pre = Integrate(samples, dt, bg, ba);
  ImuState s0;
  s0.R_WI = ExpSO3(Vec3(0.1, -0.2, 0.7));
  s0.p_WI = Vec3(1.0, 2.0, 0.3);
  s0.v_WI = Vec3(0.3, -0.1, 0.05);
  s0.gyro_bias = bg;
  s0.accel_bias = ba;
  const ImuState s1 = pre.Predict(s0);
  Mat3 R = s0.R_WI;
  Vec3 p = s0.p_WI, v = s0.v_WI;
  constexpr int kSub = 2000;
  const double h = dt / kSub;
  for (const Sample& s : samples) {
    for (int i = 0; i < kSub; ++i) {
      const Vec3 a_W = R * (s.f - ba) + kGravity_W;
      p += v * h + 0.5 * a_W * h * h;
      v += a_W * h;
      R = R * ExpSO3((s.omega - bg) * h);
    }
  }
  // Euler sub-steps of 5 us: first-order error ~ h |omega| |f| T, about 1e-6.
  constexpr double kSubstepError = 1e-5;
  EXPECT_LT((s1.R_WI - R).norm(), kSubstepError);
  EXPECT_LT((s1.v_WI - v).norm(), kSubstepError);
  EXPECT_LT((s1.p_WI - p).norm(), kSubstepError);
}

// (b) Bias Jacobians against central finite differences of re-integration.
TEST(ImuPreintegration, BiasJacobiansMatchFiniteDifferences) {
  const std::vector<Sample> samples = RandomSamples(40, 5);
  const double dt = 0.01;
  const Vec3 bg(0.01, 0.0, -0.01), ba(0.1, -0.1, 0.05);
  const ImuPreintegration pre = Integrate(samples, dt, bg, ba);
  const double eps = 1e-6;
  Mat3 dR_dbg, dv_dbg, dv_dba, dp_dbg, dp_dba;
  for (int k = 0; k < 3; ++k) {
    const Vec3 e = Vec3::Unit(k) * eps;
    const ImuPreintegration gp = Integrate(samples, dt, bg + e, ba);
    const ImuPreintegration gm = Integrate(samples, dt, bg - e, ba);
    const ImuPreintegration ap = Integrate(samples, dt, bg, ba + e);
    const ImuPreintegration am = Integrate(samples, dt, bg, ba - e);
    dR_dbg.col(k) = (LogSO3(pre.delta_R().transpose() * gp.delta_R()) -
                     LogSO3(pre.delta_R().transpose() * gm.delta_R())) /
                    (2 * eps);
    dv_dbg.col(k) = (gp.delta_v() - gm.delta_v()) / (2 * eps);
    dp_dbg.col(k) = (gp.delta_p() - gm.delta_p()) / (2 * eps);
    dv_dba.col(k) = (ap.delta_v() - am.delta_v()) / (2 * eps);
    dp_dba.col(k) = (ap.delta_p() - am.delta_p()) / (2 * eps);
  }
  // The accelerometer Jacobians and dR/dbg are exact; the gyro Jacobians of dv, dp truncate the
  // in-step sensitivity of the exact step integrals at first order in |w| dt (~1e-2), on a term
  // that is itself dt/T of the total: a relative error well under 1e-3.
  constexpr double kRelTol = 1e-3;
  EXPECT_LT((pre.dR_dbg() - dR_dbg).norm(), kRelTol * dR_dbg.norm());
  EXPECT_LT((pre.dv_dba() - dv_dba).norm(), 1e-6 * dv_dba.norm());
  EXPECT_LT((pre.dp_dba() - dp_dba).norm(), 1e-6 * dp_dba.norm());
  EXPECT_LT((pre.dv_dbg() - dv_dbg).norm(), kRelTol * dv_dbg.norm());
  EXPECT_LT((pre.dp_dbg() - dp_dbg).norm(), kRelTol * dp_dbg.norm());
}

// First-order bias correction approximates re-integration at the new bias.
TEST(ImuPreintegration, FirstOrderCorrectionApproximatesReintegration) {
  const std::vector<Sample> samples = RandomSamples(20, 7);
  const Vec3 bg(0.0, 0.0, 0.0), ba(0.0, 0.0, 0.0);
  const Vec3 dbg(0.003, -0.002, 0.004), dba(0.03, 0.02, -0.01);
  const ImuPreintegration pre = Integrate(samples, 0.01, bg, ba);
  const ImuPreintegration re = Integrate(samples, 0.01, bg + dbg, ba + dba);
  // Second-order remainder: |dbg|^2 T^2 |f| ~ 1e-6.
  EXPECT_LT(LogSO3(pre.CorrectedDeltaR(bg + dbg).transpose() * re.delta_R()).norm(), 1e-6);
  EXPECT_LT((pre.CorrectedDeltaV(bg + dbg, ba + dba) - re.delta_v()).norm(), 1e-5);
  EXPECT_LT((pre.CorrectedDeltaP(bg + dbg, ba + dba) - re.delta_p()).norm(), 1e-5);
}

// (c) Covariance against a Monte-Carlo of noisy samples.
TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  ImuNoise noise;
  noise.gyro_noise_density *= 10.0;  // larger noise, still well inside the linear regime
  noise.accel_noise_density *= 10.0;
  const std::vector<Sample> samples = RandomSamples(20, 11);
  const double dt = 0.01;
  ImuPreintegration nominal(noise, Vec3::Zero(), Vec3::Zero());
  for (const Sample& s : samples) nominal.Integrate(s.omega, s.f, dt);
  std::mt19937 rng(13);
  std::normal_distribution<double> g(0.0, 1.0);
  const double sg = noise.gyro_noise_density / std::sqrt(dt);
  const double sa = noise.accel_noise_density / std::sqrt(dt);
  constexpr int kRuns = 4000;
  Mat9 sample_cov = Mat9::Zero();
  for (int run = 0; run < kRuns; ++run) {
    ImuPreintegration noisy(noise, Vec3::Zero(), Vec3::Zero());
    for (const Sample& s : samples) {
      noisy.Integrate(s.omega + sg * Vec3(g(rng), g(rng), g(rng)),
                      s.f + sa * Vec3(g(rng), g(rng), g(rng)), dt);
    }
    Eigen::Matrix<double, 9, 1> e;
    e << LogSO3(nominal.delta_R().transpose() * noisy.delta_R()),
        noisy.delta_v() - nominal.delta_v(), noisy.delta_p() - nominal.delta_p();
    sample_cov += e * e.transpose() / kRuns;
  }
  // Each variance estimate from 4000 runs has a relative std sqrt(2/4000) = 2.2 %: allow 10 %
  // (4.5 sigma) on the diagonal, and compare the whole matrix in the metric of the predicted
  // covariance (whitened difference), where the sampling noise is ~ 9 / sqrt(4000) = 0.14.
  const Mat9& P = nominal.covariance();
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(sample_cov(i, i) / P(i, i), 1.0, 0.10) << "row " << i;
  const Eigen::LLT<Mat9> llt(P);
  const Mat9 L_inv = llt.matrixL().solve(Mat9::Identity());
  const Mat9 whitened = L_inv * sample_cov * L_inv.transpose() - Mat9::Identity();
  EXPECT_LT(whitened.norm(), 0.35);
}

// A saturated sample's error held over its step (clip_sigma_a): the predicted covariance of the
// velocity and position increments matches a Monte-Carlo of that error; the rotation's does not
// change.
TEST(ImuPreintegration, ASaturatedSamplesErrorEntersTheCovariance) {
  const std::vector<Sample> samples = RandomSamples(20, 17);
  const double dt = 0.01;
  const Vec3 clip(1.5, 0.0, 49.05);  // [m/s^2]: z at the 3DM-GX3-25's full scale
  constexpr std::size_t kClipped = 7;
  ImuPreintegration nominal(ImuNoise{}, Vec3::Zero(), Vec3::Zero());
  ImuPreintegration unclipped(ImuNoise{}, Vec3::Zero(), Vec3::Zero());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    nominal.Integrate(samples[k].omega, samples[k].f, dt, k == kClipped ? clip : Vec3::Zero());
    unclipped.Integrate(samples[k].omega, samples[k].f, dt);
  }
  std::mt19937 rng(19);
  std::normal_distribution<double> g(0.0, 1.0);
  constexpr int kRuns = 4000;
  Mat6 sample_cov = Mat6::Zero();
  for (int run = 0; run < kRuns; ++run) {
    ImuPreintegration noisy(ImuNoise{}, Vec3::Zero(), Vec3::Zero());
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const Vec3 error =
          k == kClipped ? Vec3(clip.x() * g(rng), 0.0, clip.z() * g(rng)).eval() : Vec3::Zero();
      noisy.Integrate(samples[k].omega, samples[k].f + error, dt);
    }
    Vec6 e;
    e << noisy.delta_v() - nominal.delta_v(), noisy.delta_p() - nominal.delta_p();
    sample_cov += e * e.transpose() / kRuns;
  }
  const Mat9 added = nominal.covariance() - unclipped.covariance();
  EXPECT_LT((added.block<3, 3>(0, 0).norm()), 1e-18);  // rotation: untouched
  const Mat6 P = added.block<6, 6>(3, 3);
  EXPECT_NEAR(P(2, 2), std::pow(clip.z() * dt, 2), 0.05 * std::pow(clip.z() * dt, 2));
  for (int i = 0; i < 6; ++i) {
    if (P(i, i) < 1e-10) continue;  // the axis without an error (y): nothing to compare
    EXPECT_NEAR(sample_cov(i, i) / P(i, i), 1.0, 0.10) << "row " << i;
  }
}

// (d) At rest the specific force balances gravity: no motion is predicted.
TEST(ImuPreintegration, StaticCaseKeepsGravityBalance) {
  const Mat3 R_WI = ExpSO3(Vec3(0.2, -0.1, 1.0));
  const Vec3 f_I = R_WI.transpose() * (-kGravity_W);
  ImuPreintegration pre(ImuNoise{}, Vec3::Zero(), Vec3::Zero());
  for (int k = 0; k < 100; ++k) pre.Integrate(Vec3::Zero(), f_I, 0.01);
  ImuState s0;
  s0.R_WI = R_WI;
  s0.p_WI = Vec3(1.0, 2.0, 3.0);
  const ImuState s1 = pre.Predict(s0);
  EXPECT_LT((s1.R_WI - R_WI).norm(), kRoundOff);
  EXPECT_LT(s1.v_WI.norm(), kRoundOff);
  EXPECT_LT((s1.p_WI - s0.p_WI).norm(), kRoundOff);
  // Covariance symmetric and positive definite.
  EXPECT_LT((pre.covariance() - pre.covariance().transpose()).norm(), 1e-18);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat9>(pre.covariance()).eigenvalues().minCoeff(), 0.0);
}

TEST(ImuPreintegration, IgnoresNonPositiveStep) {
  ImuPreintegration pre(ImuNoise{}, Vec3::Zero(), Vec3::Zero());
  pre.Integrate(Vec3::Ones(), Vec3::Ones(), 0.0);
  pre.Integrate(Vec3::Ones(), Vec3::Ones(), -0.1);
  pre.Integrate(Vec3::Ones(), Vec3::Ones(), std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(pre.dt(), 0.0);
  EXPECT_EQ(pre.delta_v(), Vec3::Zero());
}

}  // namespace
}  // namespace weaver::vio
