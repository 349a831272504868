#pragma once
/// Keeps the navigation pose continuous while a slow, accurate estimator corrects a fast,
/// drifting one: the stereo-visual-inertial odometry (camera rate, module vio) corrects the
/// leg-inertial odometry (control rate). The navigation pose is
///   p_fused = Rz(dyaw) p_base + d,   yaw_fused = yaw_base + dyaw,
/// roll and pitch from the base (the IMU's). A fix says what the fused pose should have been at
/// the tick the fix belongs to; the correction (d, dyaw) then moves towards the one that
/// matches it, a share dt / correction_time per tick. So a fix never makes the path follower's
/// input jump, however large it is (after a tracking loss, say): the pose glides over.
///
/// Relink() says that the slow estimator's fixes have lost their reference for a while (its
/// camera went blind, so its pose ran on inertial data alone). The next fix then moves nothing:
/// it is linked to where the fused pose is heading, and only the estimator's motion from that
/// fix on corrects the pose (fix' = L fix, with L = the correction mapping that fix onto the
/// target's fused pose).

#include "weaver/estimation/odometry.h"

namespace weaver::estimation {

/// The correction of a fused pose (see the file comment).
struct PlanarCorrection {
  Vec3 d = Vec3::Zero();  ///< translation added after the yaw rotation [m]
  double dyaw = 0.0;      ///< yaw added to the base yaw [rad]
};

/// The fused pose of `base` under `c`.
PoseEstimate ApplyCorrection(const PlanarCorrection& c, const PoseEstimate& base);

/// The correction that maps `base` onto `fused` exactly (roll and pitch are not corrected).
PlanarCorrection CorrectionBetween(const PoseEstimate& base, const PoseEstimate& fused);

/// Blends a slow estimator's fixes into a fast odometry's pose. No heap, no throw.
class OdometryAnchor {
 public:
  /// `correction_time`: time constant of the glide towards a fix [s] (> 0).
  explicit OdometryAnchor(double correction_time) : correction_time_(correction_time) {}

  /// Forgets every correction and link (identity).
  void Reset();
  /// A fix: the slow estimator's pose `fix` for the tick at which the base odometry said
  /// `base_at_fix`. Invalid or non-finite fixes are ignored (returns false).
  bool Correct(const PoseEstimate& base_at_fix, const PoseEstimate& fix);
  /// The fixes lost their reference: the next valid fix is linked, not followed (file comment).
  void Relink() { relink_ = true; }
  /// The fused pose of this tick's `base`; advances the glide by `dt` [s].
  PoseEstimate Apply(const PoseEstimate& base, double dt);

  /// A vector `v` of the fixes' frame (a velocity, say) in the base's frame: the base moving by
  /// it moves the target's fused pose by v mapped into the fixes' frame under the link.
  Vec3 FixToBase(const Vec3& v) const;

  /// The correction in use.
  const PlanarCorrection& correction() const { return current_; }
  /// The correction the glide moves towards.
  const PlanarCorrection& target() const { return target_; }

 private:
  double correction_time_;
  PlanarCorrection current_;
  PlanarCorrection target_;
  PlanarCorrection link_;  ///< maps a fix onto the fused pose it stands for (L)
  bool linked_ = false;    ///< link_ is in use (a Relink has been followed by a fix)
  bool relink_ = false;
};

}  // namespace weaver::estimation
