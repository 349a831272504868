#pragma once
/// IMU preintegration on the manifold (Forster, Carlone, Dellaert, Scaramuzza, "On-Manifold
/// Preintegration for Real-Time Visual-Inertial Odometry", TRO 2017; "Forster" below).
///
/// Between two keyframes i and j the raw samples are summarised, at a linearisation-point
/// bias (bg_bar, ba_bar), as the relative motion increments (Forster eq 33)
///   dR_ij = prod_k Exp((w_k - bg) dt_k),  dv_ij, dp_ij  (in the frame I of keyframe i),
/// their 9x9 covariance over the error state [dphi, dv, dp] (right perturbation
/// dR = dR_hat Exp(dphi), eqs 62-63) and their Jacobians with respect to the biases (eq 69),
/// so that a bias change is applied to first order (eq 44) without re-integration.
///
/// Each sample is held constant over its step (zero-order hold, the sample at t_k holds on
/// [t_k, t_k + dt)). Within a step the increments are integrated exactly for that constant rate
/// and specific force (closed-form integrals Gamma1, Gamma2 of Exp below), so a constant-rate
/// trajectory is reproduced to round-off whatever the step; Forster's Euler step is the
/// first-order truncation of the same formulas. Frames: W world (z up, gravity g_W), I the IMU
/// frame; omega_I [rad/s] and f_I (specific force, a - g, in I) [m/s^2].

#include <Eigen/Core>

#include "weaver/common/angles.h"
#include "weaver/common/types.h"

namespace weaver::vio {

/// 9x9 matrix over the preintegration error state [dphi, dv, dp].
using Mat9 = Eigen::Matrix<double, 9, 9>;

/// Gravity in W [m/s^2] (z up).
inline const Vec3 kGravity_W{0.0, 0.0, -kGravity};

/// Continuous-time IMU noise densities. Defaults: Microstrain 3DM-GX3-25 data sheet (gyro
/// noise density 0.03 deg/s/sqrt(Hz), accel noise density 80 ug/sqrt(Hz), gyro bias
/// instability 18 deg/h, accel bias instability 0.04 mg). The data sheet gives bias
/// instability B (the flat floor of the Allan deviation), not a random walk; we read it as the
/// level a rate random walk K reaches at tau0 = 100 s (Allan deviation of a random walk:
/// K sqrt(tau/3)), so K = B sqrt(3 / tau0): gyro 18 deg/h -> 1.51e-5 rad/s^2/sqrt(Hz), accel
/// 0.04 mg -> 6.80e-5 m/s^3/sqrt(Hz). These are config values: inflate them for a real unit
/// (temperature drift, vibration), as most VIO systems do.
struct ImuNoise {
  /// Gyro white noise density [rad/s/sqrt(Hz)] (0.03 deg/s/sqrt(Hz)).
  double gyro_noise_density = DegToRad(0.03);
  /// Accelerometer white noise density [m/s^2/sqrt(Hz)] (80 ug/sqrt(Hz)).
  double accel_noise_density = 80e-6 * kGravity;
  /// Gyro bias random walk [rad/s^2/sqrt(Hz)] (18 deg/h bias instability, see above).
  double gyro_random_walk = DegToRad(18.0) / 3600.0 * 0.17320508075688773;
  /// Accelerometer bias random walk [m/s^3/sqrt(Hz)] (0.04 mg bias instability, see above).
  double accel_random_walk = 0.04e-3 * kGravity * 0.17320508075688773;

  /// Field list (config loading, printing, range checks).
  template <class V>
  void VisitFields(V& v) {
    v.Field("gyro_noise_density", gyro_noise_density,
            {"rad/s/sqrt(Hz)", {1e-7, 1.0}, "gyro white noise (3DM-GX3-25: 0.03 deg/s/rtHz)"});
    v.Field("accel_noise_density", accel_noise_density,
            {"m/s^2/sqrt(Hz)", {1e-7, 10.0}, "accel white noise (3DM-GX3-25: 80 ug/rtHz)"});
    v.Field("gyro_random_walk", gyro_random_walk,
            {"rad/s^2/sqrt(Hz)", {1e-9, 1.0}, "gyro bias random walk (18 deg/h at 100 s)"});
    v.Field("accel_random_walk", accel_random_walk,
            {"m/s^3/sqrt(Hz)", {1e-9, 10.0}, "accel bias random walk (0.04 mg at 100 s)"});
  }
};

/// State of the IMU frame I in W used by Predict.
struct ImuState {
  Mat3 R_WI = Mat3::Identity();    ///< attitude of I in W
  Vec3 p_WI = Vec3::Zero();        ///< position of I in W [m]
  Vec3 v_WI = Vec3::Zero();        ///< velocity of I in W [m/s]
  Vec3 gyro_bias = Vec3::Zero();   ///< [rad/s]
  Vec3 accel_bias = Vec3::Zero();  ///< [m/s^2]
};

/// Preintegrated IMU measurements between two keyframes (see the file comment).
class ImuPreintegration {
 public:
  /// Empty preintegration (dR = I, dv = dp = 0, dt = 0) at bias (gyro_bias, accel_bias).
  ImuPreintegration(const ImuNoise& noise, const Vec3& gyro_bias, const Vec3& accel_bias);
  /// Restarts empty at a new linearisation-point bias.
  void Reset(const Vec3& gyro_bias, const Vec3& accel_bias);
  /// Adds one sample held over `dt` [s] (> 0): rate omega_I [rad/s], specific force f_I
  /// [m/s^2]. Updates the increments, the covariance (Forster eq 63) and the bias Jacobians
  /// (eq 69). Non-positive or non-finite dt is ignored. `clip_sigma_a`, `clip_sigma_g`: per
  /// axis, the std of an error the sample carries beyond the white noise [m/s^2], [rad/s] (a
  /// sample at the device's full scale: the true value lay somewhere beyond it); it enters the
  /// covariance as a discrete noise of that std held over dt.
  void Integrate(const Vec3& omega_I, const Vec3& f_I, double dt,
                 const Vec3& clip_sigma_a = Vec3::Zero(), const Vec3& clip_sigma_g = Vec3::Zero());

  /// Integrated time Delta t_ij [s].
  double dt() const { return dt_; }
  /// dR_ij at the linearisation bias.
  const Mat3& delta_R() const { return delta_R_; }
  /// dv_ij at the linearisation bias [m/s], in I of keyframe i.
  const Vec3& delta_v() const { return delta_v_; }
  /// dp_ij at the linearisation bias [m], in I of keyframe i.
  const Vec3& delta_p() const { return delta_p_; }
  /// Covariance of [dphi, dv, dp] (Forster eq 63) [rad^2, (m/s)^2, m^2].
  const Mat9& covariance() const { return covariance_; }
  /// d(dphi)/d(bg) (Forster eq 69).
  const Mat3& dR_dbg() const { return dR_dbg_; }
  /// d(dv)/d(bg).
  const Mat3& dv_dbg() const { return dv_dbg_; }
  /// d(dv)/d(ba).
  const Mat3& dv_dba() const { return dv_dba_; }
  /// d(dp)/d(bg).
  const Mat3& dp_dbg() const { return dp_dbg_; }
  /// d(dp)/d(ba).
  const Mat3& dp_dba() const { return dp_dba_; }
  /// Linearisation-point gyro bias [rad/s].
  const Vec3& gyro_bias() const { return gyro_bias_; }
  /// Linearisation-point accelerometer bias [m/s^2].
  const Vec3& accel_bias() const { return accel_bias_; }
  /// Noise densities in use.
  const ImuNoise& noise() const { return noise_; }

  /// dR_ij corrected to first order for gyro bias `bg` (Forster eq 44).
  Mat3 CorrectedDeltaR(const Vec3& bg) const;
  /// dv_ij corrected for biases (bg, ba) (Forster eq 44) [m/s].
  Vec3 CorrectedDeltaV(const Vec3& bg, const Vec3& ba) const;
  /// dp_ij corrected for biases (bg, ba) (Forster eq 44) [m].
  Vec3 CorrectedDeltaP(const Vec3& bg, const Vec3& ba) const;
  /// State at j from the state at i (Forster eq 38, with the bias-corrected increments at
  /// state_i's biases, which are carried over unchanged).
  ImuState Predict(const ImuState& state_i, const Vec3& g_W = kGravity_W) const;

 private:
  ImuNoise noise_;
  Vec3 gyro_bias_;
  Vec3 accel_bias_;
  double dt_ = 0.0;
  Mat3 delta_R_;
  Vec3 delta_v_;
  Vec3 delta_p_;
  Mat9 covariance_;
  Mat3 dR_dbg_, dv_dbg_, dv_dba_, dp_dbg_, dp_dba_;
};

}  // namespace weaver::vio
