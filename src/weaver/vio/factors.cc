#include "weaver/vio/factors.h"

#include <Eigen/Cholesky>
#include <utility>

#include "weaver/vio/so3.h"

namespace weaver::vio {
namespace {

/// d(q * [dtheta/2, 1]) / d dtheta for q = (x, y, z, w): 0.5 [w I + [v]x; -v^T] (4x3).
Eigen::Matrix<double, 4, 3> QuaternionPlusJacobian(const double* q_xyzw) {
  const Vec3 v(q_xyzw[0], q_xyzw[1], q_xyzw[2]);
  const double w = q_xyzw[3];
  Eigen::Matrix<double, 4, 3> J;
  J.topRows<3>() = 0.5 * (w * Mat3::Identity() + Hat(v));
  J.bottomRows<1>() = -0.5 * v.transpose();
  return J;
}

}  // namespace

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x + 3);
  const Vec3 dtheta(delta[3], delta[4], delta[5]);
  const Eigen::Quaterniond q_new = (q * Eigen::Quaterniond(ExpSO3(dtheta))).normalized();
  for (int k = 0; k < 3; ++k) x_plus_delta[k] = x[k] + delta[k];
  Eigen::Map<Eigen::Quaterniond>(x_plus_delta + 3) = q_new;
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topLeftCorner<3, 3>().setIdentity();
  J.bottomRightCorner<4, 3>() = QuaternionPlusJacobian(x + 3);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Map<const Eigen::Quaterniond> q_x(x + 3), q_y(y + 3);
  const Vec3 dtheta = LogSO3((q_x.conjugate() * q_y).toRotationMatrix());
  for (int k = 0; k < 3; ++k) {
    y_minus_x[k] = y[k] - x[k];
    y_minus_x[3 + k] = dtheta[k];
  }
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J = PoseTangentToAmbient(x);
  return true;
}

Eigen::Matrix<double, 6, 7> PoseTangentToAmbient(const double* pose) {
  // P^T P = I/4 for a unit quaternion, so 4 P^T is P's left inverse.
  Eigen::Matrix<double, 6, 7> M = Eigen::Matrix<double, 6, 7>::Zero();
  M.topLeftCorner<3, 3>().setIdentity();
  M.bottomRightCorner<3, 4>() = 4.0 * QuaternionPlusJacobian(pose + 3).transpose();
  return M;
}

StereoGeometry MakeStereoGeometry(const StereoRig& rig, const Vec3& p_BI) {
  StereoGeometry g;
  g.fx = rig.fx;
  g.fy = rig.fy;
  g.cx = rig.cx;
  g.cy = rig.cy;
  g.baseline = rig.baseline;
  g.R_IC = rig.X_BC.linear();
  g.p_IC = rig.X_BC.translation() - p_BI;
  return g;
}

Vec3 TriangulateStereo(const StereoGeometry& g, const Vec2& uv_left, double disparity) {
  const double z = g.fx * g.baseline / disparity;
  return {(uv_left.x() - g.cx) / g.fx * z, (uv_left.y() - g.cy) / g.fy * z, z};
}

template <int kRows>
bool StereoReprojectionFactor<kRows>::Evaluate(double const* const* parameters, double* residuals,
                                               double** jacobians) const {
  const StereoGeometry& g = *geometry_;
  const Eigen::Map<const Vec3> p_WI(parameters[0]);
  const Eigen::Map<const Eigen::Quaterniond> q_WI(parameters[0] + 3);
  const Eigen::Map<const Vec3> p_WL(parameters[1]);
  const Mat3 R_WI = q_WI.toRotationMatrix();
  const Vec3 p_IL = R_WI.transpose() * (p_WL - p_WI);
  const Vec3 p_CL = g.R_IC.transpose() * (p_IL - g.p_IC);
  const double z = p_CL.z();
  if (!(z > 0.01)) return false;
  const double inv_z = 1.0 / z;
  Eigen::Matrix<double, kRows, 1> predicted;
  predicted[0] = g.fx * p_CL.x() * inv_z + g.cx;
  predicted[1] = g.fy * p_CL.y() * inv_z + g.cy;
  if constexpr (kRows == 3) predicted[2] = g.fx * (p_CL.x() - g.baseline) * inv_z + g.cx;
  Eigen::Map<Eigen::Matrix<double, kRows, 1>> r(residuals);
  r = (predicted - measured_) * inv_sigma_;
  if (jacobians == nullptr) return true;

  // d(pixels)/d(p_CL), then the chain through p_CL = R_IC^T (R_WI^T (p_WL - p_WI) - p_IC).
  Eigen::Matrix<double, kRows, 3> d_pix;
  d_pix.row(0) << g.fx * inv_z, 0.0, -g.fx * p_CL.x() * inv_z * inv_z;
  d_pix.row(1) << 0.0, g.fy * inv_z, -g.fy * p_CL.y() * inv_z * inv_z;
  if constexpr (kRows == 3) {
    d_pix.row(2) << g.fx * inv_z, 0.0, -g.fx * (p_CL.x() - g.baseline) * inv_z * inv_z;
  }
  d_pix *= inv_sigma_;
  const Mat3 R_CW = g.R_IC.transpose() * R_WI.transpose();
  if (jacobians[0] != nullptr) {
    Eigen::Matrix<double, kRows, 6> J_tan;
    J_tan.template leftCols<3>() = -d_pix * R_CW;
    // Right perturbation: p_IL(theta) = Exp(-dtheta) p_IL ~ p_IL + [p_IL]x dtheta.
    J_tan.template rightCols<3>() = d_pix * g.R_IC.transpose() * Hat(p_IL);
    Eigen::Map<Eigen::Matrix<double, kRows, 7, Eigen::RowMajor>> J_pose(jacobians[0]);
    J_pose = J_tan * PoseTangentToAmbient(parameters[0]);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<Eigen::Matrix<double, kRows, 3, Eigen::RowMajor>> J_point(jacobians[1]);
    J_point = d_pix * R_CW;
  }
  return true;
}

template class StereoReprojectionFactor<2>;
template class StereoReprojectionFactor<3>;

ImuFactor::ImuFactor(const ImuPreintegration& pre) : preintegration(pre) {
  Eigen::Matrix<double, 15, 15> cov = Eigen::Matrix<double, 15, 15>::Zero();
  cov.topLeftCorner<9, 9>() = pre.covariance();
  const ImuNoise& n = pre.noise();
  cov.block<3, 3>(9, 9) = Mat3::Identity() * n.gyro_random_walk * n.gyro_random_walk * pre.dt();
  cov.block<3, 3>(12, 12) = Mat3::Identity() * n.accel_random_walk * n.accel_random_walk * pre.dt();
  // Guard a (near) zero interval: a tiny floor keeps the information finite.
  cov += Eigen::Matrix<double, 15, 15>::Identity() * 1e-14;
  const Eigen::Matrix<double, 15, 15> info = cov.inverse();
  sqrt_info = Eigen::LLT<Eigen::Matrix<double, 15, 15>>(0.5 * (info + info.transpose())).matrixU();
}

ceres::CostFunction* ImuFactor::Create(const ImuPreintegration& pre) {
  return new ceres::AutoDiffCostFunction<ImuFactor, 15, kPoseSize, kSpeedBiasSize, kPoseSize,
                                         kSpeedBiasSize>(new ImuFactor(pre));
}

VelocityShift VelocityShift::FromPreintegration(const ImuPreintegration& pre,
                                                bool measurement_first) {
  // Forster eq 33 over [t_a, t_b]: v_b = v_a + g dt + R_a dv, R_b = R_a dR.
  VelocityShift s;
  const Vec3 g_dt = kGravity_W * pre.dt();
  if (measurement_first) {  // a = m, b = k: R_m^T v_m = dR R_k^T (v_k - g dt) - dv
    s.A = pre.delta_R();
    s.w = g_dt;
    s.c = -pre.delta_v();
  } else {  // a = k, b = m: R_m^T v_m = dR^T R_k^T (v_k + g dt) + dR^T dv
    s.A = pre.delta_R().transpose();
    s.w = -g_dt;
    s.c = s.A * pre.delta_v();
  }
  return s;
}

ceres::CostFunction* LegVelocityFactor::Create(const Vec3& v_WI_I, double sigma,
                                               const VelocityShift& shift) {
  return new ceres::AutoDiffCostFunction<LegVelocityFactor, 3, kPoseSize, kSpeedBiasSize,
                                         kLegBiasSize>(new LegVelocityFactor(v_WI_I, sigma, shift));
}

ceres::CostFunction* LegVelocityFactor::CreateUnbiased(const Vec3& v_WI_I, double sigma,
                                                       const VelocityShift& shift) {
  return new ceres::AutoDiffCostFunction<LegVelocityFactor, 3, kPoseSize, kSpeedBiasSize>(
      new LegVelocityFactor(v_WI_I, sigma, shift));
}

bool LegBiasWalkFactor::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  for (int k = 0; k < 3; ++k) residuals[k] = (parameters[1][k] - parameters[0][k]) * inv_sigma_;
  for (int b = 0; b < 2; ++b) {
    if (jacobians == nullptr || jacobians[b] == nullptr) continue;
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[b]);
    J = Eigen::Matrix3d::Identity() * (b == 0 ? -inv_sigma_ : inv_sigma_);
  }
  return true;
}

LinearPriorFactor::LinearPriorFactor(std::vector<PriorBlock> blocks, Eigen::MatrixXd J,
                                     Eigen::VectorXd r0)
    : blocks_(std::move(blocks)), J_(std::move(J)), r0_(std::move(r0)) {
  for (const PriorBlock& b : blocks_) mutable_parameter_block_sizes()->push_back(b.size);
  set_num_residuals(static_cast<int>(r0_.size()));
}

bool LinearPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
  r = r0_;
  int col = 0;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const PriorBlock& block = blocks_[b];
    const double* x = parameters[b];
    const int n_tan = block.tangent_size();
    Eigen::VectorXd dx(n_tan);
    Eigen::MatrixXd J_amb;
    if (block.kind == BlockKind::kPose) {
      const Eigen::Map<const Eigen::Quaterniond> q0(block.x0.data() + 3), q(x + 3);
      const Vec3 dtheta = LogSO3((q0.conjugate() * q).toRotationMatrix());
      for (int k = 0; k < 3; ++k) dx[k] = x[k] - block.x0[static_cast<std::size_t>(k)];
      dx.tail<3>() = dtheta;
      if (jacobians != nullptr && jacobians[b] != nullptr) {
        Eigen::Matrix<double, 6, 6> d_minus = Eigen::Matrix<double, 6, 6>::Identity();
        d_minus.bottomRightCorner<3, 3>() = InverseRightJacobianSO3(dtheta);
        J_amb = J_.middleCols(col, 6) * d_minus * PoseTangentToAmbient(x);
      }
    } else {
      for (int k = 0; k < n_tan; ++k) dx[k] = x[k] - block.x0[static_cast<std::size_t>(k)];
      if (jacobians != nullptr && jacobians[b] != nullptr) J_amb = J_.middleCols(col, n_tan);
    }
    r += J_.middleCols(col, n_tan) * dx;
    if (jacobians != nullptr && jacobians[b] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J_out(
          jacobians[b], num_residuals(), block.size);
      J_out = J_amb;
    }
    col += n_tan;
  }
  return true;
}

}  // namespace weaver::vio
