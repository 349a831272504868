#include "weaver/vio/imu_preintegration.h"

#include <cmath>

#include "weaver/vio/so3.h"

namespace weaver::vio {
namespace {

/// Closed-form integrals of Exp over one zero-order-hold step of length dt at constant rate w:
///   gamma1 = int_0^dt Exp(w s) ds,  gamma2 = int_0^dt (dt - s) Exp(w s) ds.
/// With theta = |w| dt and W = [w]x, Exp(w s) = I + sin(|w|s)/|w| W + (1-cos(|w|s))/|w|^2 W^2
/// integrates term by term to the coefficients c1..c3 below (series near theta = 0).
struct StepIntegrals {
  Mat3 gamma1;
  Mat3 gamma2;
};

StepIntegrals IntegrateExp(const Vec3& w, double dt) {
  const double theta = w.norm() * dt;
  const double t2 = theta * theta;
  double c1, c2, c3;  // (1-cos)/t^2, (t-sin)/t^3, (t^2/2-1+cos)/t^4
  if (theta < 1e-3) {
    c1 = 0.5 - t2 / 24.0;
    c2 = 1.0 / 6.0 - t2 / 120.0;
    c3 = 1.0 / 24.0 - t2 / 720.0;
  } else {
    c1 = (1.0 - std::cos(theta)) / t2;
    c2 = (theta - std::sin(theta)) / (t2 * theta);
    c3 = (0.5 * t2 - 1.0 + std::cos(theta)) / (t2 * t2);
  }
  const Mat3 W = Hat(w);
  const Mat3 W2 = W * W;
  const Mat3 I = Mat3::Identity();
  return {dt * (I + c1 * dt * W + c2 * dt * dt * W2),
          dt * dt * (0.5 * I + c2 * dt * W + c3 * dt * dt * W2)};
}

}  // namespace

ImuPreintegration::ImuPreintegration(const ImuNoise& noise, const Vec3& gyro_bias,
                                     const Vec3& accel_bias)
    : noise_(noise) {
  Reset(gyro_bias, accel_bias);
}

void ImuPreintegration::Reset(const Vec3& gyro_bias, const Vec3& accel_bias) {
  gyro_bias_ = gyro_bias;
  accel_bias_ = accel_bias;
  dt_ = 0.0;
  delta_R_.setIdentity();
  delta_v_.setZero();
  delta_p_.setZero();
  covariance_.setZero();
  dR_dbg_.setZero();
  dv_dbg_.setZero();
  dv_dba_.setZero();
  dp_dbg_.setZero();
  dp_dba_.setZero();
}

void ImuPreintegration::Integrate(const Vec3& omega_I, const Vec3& f_I, double dt,
                                  const Vec3& clip_sigma_a, const Vec3& clip_sigma_g) {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  const Vec3 w = omega_I - gyro_bias_;
  const Vec3 a = f_I - accel_bias_;
  const Mat3 R_inc = ExpSO3(w * dt);
  const Mat3 Jr = RightJacobianSO3(w * dt);
  const StepIntegrals g = IntegrateExp(w, dt);
  const Vec3 g1a = g.gamma1 * a;
  const Vec3 g2a = g.gamma2 * a;
  // First-order sensitivity of gamma1 a and gamma2 a to the rate inside the step.
  const Mat3 dg1a_dw = -0.5 * dt * dt * Hat(a);
  const Mat3 dg2a_dw = -(dt * dt * dt / 6.0) * Hat(a);
  const Mat3& dR = delta_R_;

  // Error-state transition A and noise inputs B (Forster eq 62, exact-step variant).
  Mat9 A = Mat9::Identity();
  A.block<3, 3>(0, 0) = R_inc.transpose();
  A.block<3, 3>(3, 0) = -dR * Hat(g1a);
  A.block<3, 3>(6, 0) = -dR * Hat(g2a);
  A.block<3, 3>(6, 3) = Mat3::Identity() * dt;
  Eigen::Matrix<double, 9, 3> B_g, B_a;
  B_g << Jr * dt, dR * dg1a_dw, dR * dg2a_dw;
  B_a << Mat3::Zero(), dR * g.gamma1, dR * g.gamma2;
  // Discrete white noise from the densities: variance density^2 / dt per sample.
  const double q_g = noise_.gyro_noise_density * noise_.gyro_noise_density / dt;
  const double q_a = noise_.accel_noise_density * noise_.accel_noise_density / dt;
  covariance_ =
      A * covariance_ * A.transpose() + q_g * B_g * B_g.transpose() + q_a * B_a * B_a.transpose();
  // A held error of known std: variance sigma^2 per axis over the whole step (not a density).
  if (clip_sigma_a.squaredNorm() > 0.0) {
    covariance_ += B_a * clip_sigma_a.cwiseAbs2().asDiagonal() * B_a.transpose();
  }
  if (clip_sigma_g.squaredNorm() > 0.0) {
    covariance_ += B_g * clip_sigma_g.cwiseAbs2().asDiagonal() * B_g.transpose();
  }

  // Bias Jacobians (Forster eq 69): a bias change enters as -dw, -da. Position first: it
  // reads the velocity and rotation Jacobians of step k.
  dp_dbg_ += dv_dbg_ * dt - dR * Hat(g2a) * dR_dbg_ - dR * dg2a_dw;
  dp_dba_ += dv_dba_ * dt - dR * g.gamma2;
  dv_dbg_ += -dR * Hat(g1a) * dR_dbg_ - dR * dg1a_dw;
  dv_dba_ += -dR * g.gamma1;
  dR_dbg_ = R_inc.transpose() * dR_dbg_ - Jr * dt;

  // Increments (position first: it reads dv_k and dR_k).
  delta_p_ += delta_v_ * dt + dR * g2a;
  delta_v_ += dR * g1a;
  delta_R_ = dR * R_inc;
  // Keep dR orthonormal against round-off over long intervals.
  delta_R_ = Eigen::Quaterniond(delta_R_).normalized().toRotationMatrix();
  dt_ += dt;
}

Mat3 ImuPreintegration::CorrectedDeltaR(const Vec3& bg) const {
  return delta_R_ * ExpSO3(dR_dbg_ * (bg - gyro_bias_));
}

Vec3 ImuPreintegration::CorrectedDeltaV(const Vec3& bg, const Vec3& ba) const {
  return delta_v_ + dv_dbg_ * (bg - gyro_bias_) + dv_dba_ * (ba - accel_bias_);
}

Vec3 ImuPreintegration::CorrectedDeltaP(const Vec3& bg, const Vec3& ba) const {
  return delta_p_ + dp_dbg_ * (bg - gyro_bias_) + dp_dba_ * (ba - accel_bias_);
}

ImuState ImuPreintegration::Predict(const ImuState& s, const Vec3& g_W) const {
  ImuState out = s;
  const double T = dt_;
  out.R_WI = s.R_WI * CorrectedDeltaR(s.gyro_bias);
  out.v_WI = s.v_WI + g_W * T + s.R_WI * CorrectedDeltaV(s.gyro_bias, s.accel_bias);
  out.p_WI =
      s.p_WI + s.v_WI * T + 0.5 * g_W * T * T + s.R_WI * CorrectedDeltaP(s.gyro_bias, s.accel_bias);
  return out;
}

}  // namespace weaver::vio
