#pragma once
/// Ceres parameter blocks, manifold and cost functions of the sliding-window estimator.
///
/// Parameter blocks (all double arrays):
///   pose[7]       = [p_WI (3) [m], q_WI (x, y, z, w)]: the IMU frame I in W;
///   speed_bias[9] = [v_WI (3) [m/s], gyro bias (3) [rad/s], accel bias (3) [m/s^2]];
///   leg_bias[3]   = b_L [m/s]: the legs' velocity bias in I (what slipping feet add);
///   point[3]      = p_WL [m]: a landmark in W.
/// The pose lives on R^3 x SO(3) with the right perturbation (PoseManifold):
///   pose [+] [dp, dtheta] = [p + dp, q * Exp(dtheta)],  dtheta in I [rad].
/// Analytic factors compute Jacobians in this tangent space and hand Ceres ambient Jacobians
/// J_amb = J_tan * M with M = PoseManifold's MinusJacobian at the pose, so that Ceres' product
/// J_amb * PlusJacobian gives J_tan back exactly (M * PlusJacobian = I).

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <cmath>
#include <memory>
#include <vector>

#include "weaver/vio/imu_preintegration.h"
#include "weaver/vio/vio_types.h"

namespace weaver::vio {

/// Ambient size of a pose block.
inline constexpr int kPoseSize = 7;
/// Tangent size of a pose block.
inline constexpr int kPoseTangentSize = 6;
/// Size of a speed-and-bias block.
inline constexpr int kSpeedBiasSize = 9;
/// Size of a leg velocity bias block.
inline constexpr int kLegBiasSize = 3;
/// Size of a landmark block.
inline constexpr int kPointSize = 3;

/// R^3 x SO(3) with right perturbation on the rotation (see the file comment).
class PoseManifold final : public ceres::Manifold {
 public:
  /// 7.
  int AmbientSize() const override { return kPoseSize; }
  /// 6.
  int TangentSize() const override { return kPoseTangentSize; }
  /// [p + dp, q * Exp(dtheta)].
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  /// d Plus / d delta at delta = 0 (7x6, row-major).
  bool PlusJacobian(const double* x, double* jacobian) const override;
  /// [p_y - p_x, Log(q_x^-1 q_y)].
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  /// d Minus(y, x) / d y at y = x (6x7, row-major): the left inverse of PlusJacobian.
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// 6x7 matrix M with M * PlusJacobian(x) = I6 for the pose block x (PoseManifold::MinusJacobian).
Eigen::Matrix<double, 6, 7> PoseTangentToAmbient(const double* pose);

/// Fixed geometry shared by all stereo reprojection factors: intrinsics, baseline and the left
/// camera in I (X_IC = X_BI^-1 X_BC, X_BI a pure translation p_BI).
struct StereoGeometry {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  ///< [px]
  double baseline = 0.0;                          ///< [m]
  Mat3 R_IC = Mat3::Identity();                   ///< left camera attitude in I
  Vec3 p_IC = Vec3::Zero();                       ///< left camera origin in I [m]
};

/// Builds the geometry from the rig and the IMU position p_BI [m].
StereoGeometry MakeStereoGeometry(const StereoRig& rig, const Vec3& p_BI);

/// Point in the left camera frame C from a pixel and a disparity [px] (> 0):
/// z = fx b / d, p_C = z [(u - cx)/fx, (v - cy)/fy, 1].
Vec3 TriangulateStereo(const StereoGeometry& geometry, const Vec2& uv_left, double disparity);

/// Stereo reprojection residual of landmark p_WL seen from pose X_WI, whitened by the pixel
/// sigma [px]: rows (u_left, v_left) and, for kRows = 3, u_right = fx (x_C - b)/z_C + cx.
/// Analytic Jacobians. Evaluate fails (returns false) for a point closer than 1 cm to the
/// camera plane or behind it.
template <int kRows>
class StereoReprojectionFactor final
    : public ceres::SizedCostFunction<kRows, kPoseSize, kPointSize> {
 public:
  /// `measured` = (u_left, v_left[, u_right]) [px]; `geometry` must outlive the factor.
  StereoReprojectionFactor(const StereoGeometry* geometry,
                           const Eigen::Matrix<double, kRows, 1>& measured, double pixel_sigma)
      : geometry_(geometry), measured_(measured), inv_sigma_(1.0 / pixel_sigma) {}
  /// Residual (predicted - measured) / sigma and Jacobians.
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const StereoGeometry* geometry_;
  Eigen::Matrix<double, kRows, 1> measured_;
  double inv_sigma_;
};

/// IMU preintegration factor between keyframes i and j (Forster eq 45) plus the bias random
/// walk (bg_j - bg_i, ba_j - ba_i, covariance density^2 Delta t): 15 residuals
/// [r_dR, r_dv, r_dp, r_bg, r_ba], whitened by the inverse square root of the covariance
/// blockdiag(Sigma_ij (eq 63), sigma_bg^2 dt I, sigma_ba^2 dt I). Blocks: pose_i, speed_bias_i,
/// pose_j, speed_bias_j. Differentiated automatically.
struct ImuFactor {
  /// Copies the preintegration and factors its information matrix.
  explicit ImuFactor(const ImuPreintegration& preintegration);
  /// Templated residual (Ceres AutoDiffCostFunction functor).
  template <class T>
  bool operator()(const T* pose_i, const T* sb_i, const T* pose_j, const T* sb_j,
                  T* residuals) const;
  /// The Ceres cost function over this functor.
  static ceres::CostFunction* Create(const ImuPreintegration& preintegration);

  ImuPreintegration preintegration;         ///< the measurement
  Eigen::Matrix<double, 15, 15> sqrt_info;  ///< upper-triangular L^T with L L^T = Sigma^-1
};

/// The IMU between a keyframe at t_k and a measurement at t_m: the velocity of I at t_m in
/// the axes of I at t_m is A R_WI,k^T (v_WI,k - w) + c (Forster eq 33 solved for the earlier
/// or the later state). Identity at t_m = t_k.
struct VelocityShift {
  Mat3 A = Mat3::Identity();  ///< dR (t_m before t_k), dR^T (after) [-]
  Vec3 w = Vec3::Zero();      ///< g dt (before), -g dt (after) [m/s]
  Vec3 c = Vec3::Zero();      ///< -dv (before), dR^T dv (after) [m/s]
  /// From the preintegration over [min(t_m, t_k), max(t_m, t_k)]; `measurement_first`:
  /// t_m < t_k.
  static VelocityShift FromPreintegration(const ImuPreintegration& pre, bool measurement_first);
};

/// Leg-kinematics velocity factor on one keyframe k for a measurement at t_m:
/// r = (v_I(t_m) + b_L - v_WI_I) / sigma, with v_I(t_m) the keyframe's velocity carried to the
/// measurement's instant by the IMU (VelocityShift; the legs are averaged over a period that
/// ends before the frame, and the gait's velocity changes within it), v_WI_I = v_WB_B +
/// omega_I x p_BI the leg-kinematics velocity of B moved to the IMU point (I and B share
/// axes), and b_L the legs' bias: the legs measure the body's velocity plus b_L plus white
/// noise (the model of VILENS, Wisth et al., T-RO 2023). Blocks: pose, speed_bias, leg_bias
/// (Create), or pose, speed_bias with b_L = 0 (CreateUnbiased). 3 residuals.
struct LegVelocityFactor {
  /// `v_WI_I` [m/s] measured velocity of I expressed in I, `sigma` [m/s] per axis, `shift`
  /// from the keyframe to the measurement.
  LegVelocityFactor(const Vec3& v_measured_I, double sigma, const VelocityShift& to_legs = {})
      : v_WI_I(v_measured_I), inv_sigma(1.0 / sigma), shift(to_legs) {}
  /// Templated residual with the legs' bias.
  template <class T>
  bool operator()(const T* pose, const T* sb, const T* leg_bias, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_WI(pose + 3);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> v_WI(sb);
    const Eigen::Matrix<T, 3, 1> v_k = q_WI.conjugate() * (v_WI - shift.w.cast<T>());
    const Eigen::Matrix<T, 3, 1> v_I = shift.A.cast<T>() * v_k + shift.c.cast<T>();
    for (int k = 0; k < 3; ++k) {
      residuals[k] = (v_I[k] + leg_bias[k] - T(v_WI_I[k])) * T(inv_sigma);
    }
    return true;
  }
  /// Templated residual without a bias (b_L = 0).
  template <class T>
  bool operator()(const T* pose, const T* sb, T* residuals) const {
    const T zero[3] = {T(0.0), T(0.0), T(0.0)};
    return (*this)(pose, sb, zero, residuals);
  }
  /// The Ceres cost function over this functor, with the bias block.
  static ceres::CostFunction* Create(const Vec3& v_WI_I, double sigma,
                                     const VelocityShift& shift = {});
  /// The Ceres cost function over this functor, without it.
  static ceres::CostFunction* CreateUnbiased(const Vec3& v_WI_I, double sigma,
                                             const VelocityShift& shift = {});

  Vec3 v_WI_I;          ///< [m/s]
  double inv_sigma;     ///< [s/m]
  VelocityShift shift;  ///< keyframe to measurement
};

/// Random walk of the legs' bias between keyframes i and j, dt apart:
/// r = (b_L,j - b_L,i) / (sigma_walk sqrt(dt)). Blocks: leg_bias_i, leg_bias_j. 3 residuals.
class LegBiasWalkFactor final : public ceres::SizedCostFunction<3, kLegBiasSize, kLegBiasSize> {
 public:
  /// `walk` [m/s/sqrt(s)] density, `dt` [s] (both > 0).
  LegBiasWalkFactor(double walk, double dt) : inv_sigma_(1.0 / (walk * std::sqrt(dt))) {}
  /// Residual and Jacobians (+-I / sigma).
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double inv_sigma_;
};

/// Kind of a parameter block in a linear prior.
enum class BlockKind { kPose, kVector };

/// One parameter block of a linear prior: its kind, ambient size and linearisation point x0.
struct PriorBlock {
  BlockKind kind = BlockKind::kVector;  ///< pose (7/6) or Euclidean vector
  int size = 0;                         ///< ambient size (pose: 7)
  std::vector<double> x0;               ///< linearisation point
  /// Tangent size (pose: 6).
  int tangent_size() const { return kind == BlockKind::kPose ? kPoseTangentSize : size; }
};

/// Linear(ised) prior r = r0 + J (x [-] x0) over a list of blocks: the marginalisation factor
/// of a sliding-window estimator (Leutenegger et al., "Keyframe-based visual-inertial odometry
/// using nonlinear optimization", IJRR 2015, sec IV.E) and, with r0 = 0, the initial prior.
/// [-] is the PoseManifold Minus for poses, subtraction otherwise; its tangent Jacobian for the
/// rotation is Jr^-1(Log(q0^-1 q)).
class LinearPriorFactor final : public ceres::CostFunction {
 public:
  /// `J` (rows x sum of tangent sizes) and `r0` (rows), already whitened.
  LinearPriorFactor(std::vector<PriorBlock> blocks, Eigen::MatrixXd J, Eigen::VectorXd r0);
  /// Residual and Jacobians.
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  /// The blocks, in parameter order.
  const std::vector<PriorBlock>& blocks() const { return blocks_; }
  /// The whitened Jacobian J (rows x sum of tangent sizes).
  const Eigen::MatrixXd& J() const { return J_; }
  /// The whitened residual r0 at x0.
  const Eigen::VectorXd& r0() const { return r0_; }

 private:
  std::vector<PriorBlock> blocks_;
  Eigen::MatrixXd J_;
  Eigen::VectorXd r0_;
};

// ---------------------------------------------------------------------------------------------
// Template definitions.

template <class T>
bool ImuFactor::operator()(const T* pose_i, const T* sb_i, const T* pose_j, const T* sb_j,
                           T* residuals) const {
  using V3 = Eigen::Matrix<T, 3, 1>;
  const Eigen::Map<const V3> p_i(pose_i), p_j(pose_j);
  const Eigen::Map<const Eigen::Quaternion<T>> q_i(pose_i + 3), q_j(pose_j + 3);
  const Eigen::Map<const V3> v_i(sb_i), bg_i(sb_i + 3), ba_i(sb_i + 6);
  const Eigen::Map<const V3> v_j(sb_j), bg_j(sb_j + 3), ba_j(sb_j + 6);
  const ImuPreintegration& pre = preintegration;
  const V3 dbg = bg_i - pre.gyro_bias().cast<T>();
  const V3 dba = ba_i - pre.accel_bias().cast<T>();
  // Bias-corrected increments (Forster eq 44).
  const V3 dphi = pre.dR_dbg().cast<T>() * dbg;
  T q_corr_wxyz[4];
  ceres::AngleAxisToQuaternion(dphi.data(), q_corr_wxyz);
  const Eigen::Quaternion<T> q_corr(q_corr_wxyz[0], q_corr_wxyz[1], q_corr_wxyz[2], q_corr_wxyz[3]);
  const Eigen::Quaternion<T> q_dR = Eigen::Quaterniond(pre.delta_R()).template cast<T>() * q_corr;
  const V3 dv =
      pre.delta_v().cast<T>() + pre.dv_dbg().cast<T>() * dbg + pre.dv_dba().cast<T>() * dba;
  const V3 dp =
      pre.delta_p().cast<T>() + pre.dp_dbg().cast<T>() * dbg + pre.dp_dba().cast<T>() * dba;
  // Residuals (Forster eq 45).
  const Eigen::Quaternion<T> q_err = q_dR.conjugate() * q_i.conjugate() * q_j;
  const T q_err_wxyz[4] = {q_err.w(), q_err.x(), q_err.y(), q_err.z()};
  Eigen::Matrix<T, 15, 1> r;
  T r_R[3];
  ceres::QuaternionToAngleAxis(q_err_wxyz, r_R);
  const T dt(pre.dt());
  const V3 g = kGravity_W.cast<T>();
  r.template segment<3>(0) = V3(r_R[0], r_R[1], r_R[2]);
  r.template segment<3>(3) = q_i.conjugate() * (v_j - v_i - g * dt) - dv;
  r.template segment<3>(6) = q_i.conjugate() * (p_j - p_i - v_i * dt - T(0.5) * g * dt * dt) - dp;
  r.template segment<3>(9) = bg_j - bg_i;
  r.template segment<3>(12) = ba_j - ba_i;
  Eigen::Map<Eigen::Matrix<T, 15, 1>> out(residuals);
  out = sqrt_info.cast<T>() * r;
  return true;
}

}  // namespace weaver::vio
