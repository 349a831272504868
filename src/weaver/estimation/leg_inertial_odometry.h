#pragma once
/// Leg-inertial odometry: attitude from the IMU, body displacement from stance-foot kinematics.
///
/// A foot that stays in stance from one tick to the next does not move in W, so
///   p_WB(t) + R_WB(t) p_BF(t) = p_WB(t-1) + R_WB(t-1) p_BF(t-1),
/// and every such foot gives one estimate of the displacement
///   p_WB(t) - p_WB(t-1) = R_WB(t-1) p_BF(t-1) - R_WB(t) p_BF(t).
/// The estimator takes the median, per axis of W, over the feet on the ground at both ticks (a
/// foot that just touched down is not used until its second tick): one foot of three that slips
/// or is wrongly taken as on the ground does not move the estimate, where the mean would carry
/// a third of its error (with two feet the median is their mean). Which feet are on the ground
/// is the caller's judgement (the controller: scheduled stance and loaded by (1)).
/// Not in the paper, which uses visual-inertial odometry (sec 4.1.1).

#include <array>
#include <cstdint>

#include "weaver/common/angles.h"
#include "weaver/estimation/odometry.h"

namespace weaver::estimation {

/// Number of feet the estimator takes (Weaver's six legs, indexed like LegId).
inline constexpr int kOdometryFeet = 6;

/// One tick of measurements.
struct LegInertialMeasurement {
  double stamp = 0.0;                        ///< [s], strictly increasing
  RollPitchYaw rpy_WB;                       ///< body attitude from the IMU [rad]
  std::array<Vec3, kOdometryFeet> p_BF{};    ///< foot tip positions in B (forward kinematics) [m]
  std::array<bool, kOdometryFeet> stance{};  ///< foot in ground contact
};

/// Result of one Update().
enum class LegOdometryStatus : std::uint8_t {
  kUpdated = 0,     ///< displacement from at least one foot in stance at both ticks
  kNoSupport = 1,   ///< no foot in stance at both ticks: position held, attitude updated
  kFirst = 2,       ///< first measurement after Reset: nothing to compare with yet
  kRejected = 3,    ///< non-finite value or non-increasing stamp: measurement ignored
  kNotStarted = 4,  ///< Reset was never called
};

/// Leg-inertial odometry (see the file comment). No heap, no throw.
class LegInertialOdometry final : public Odometry {
 public:
  /// kLegInertial.
  OdometrySource source() const override { return OdometrySource::kLegInertial; }
  /// The latest estimate (valid after Reset).
  const PoseEstimate& estimate() const override { return estimate_; }
  /// Starts at `initial` (its stamp is ignored; the next measurement starts the integration).
  void Reset(const PoseEstimate& initial) override;
  /// Integrates one tick of measurements.
  LegOdometryStatus Update(const LegInertialMeasurement& m);

  /// Ticks without any usable support foot since Reset.
  std::int64_t no_support_count() const { return no_support_count_; }
  /// Measurements rejected since Reset.
  std::int64_t rejected_count() const { return rejected_count_; }

 private:
  PoseEstimate estimate_;
  LegInertialMeasurement previous_;
  bool started_ = false;
  bool have_previous_ = false;
  std::int64_t no_support_count_ = 0;
  std::int64_t rejected_count_ = 0;
};

}  // namespace weaver::estimation
