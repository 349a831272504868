#pragma once
/// The legs' velocity factor judged against the truth: each velocity the VIO feed queued
/// (stack/vio_feed.h: the stance legs' mean body velocity over vio.leg_velocity_period, in B)
/// beside the simulator's body velocity over the same interval, in the true B. This is how
/// vio.leg_velocity_sigma is measured (docs/vio.md "The legs' weight"); summary.json reports
/// it as odometry.front_end.leg_velocity_*.

#include <cstdint>
#include <deque>
#include <limits>

#include "weaver/common/types.h"
#include "weaver/vio/vio_types.h"

namespace weaver::experiments {

/// The comparison over a run: errors are legs minus truth, in each one's own body frame.
struct LegVelocityFigures {
  std::uint64_t checked = 0;   ///< leg velocities compared
  Vec3 bias = Vec3::Zero();    ///< mean error per body axis (x forward, y left, z up) [m/s]
  Vec3 rms = Vec3::Zero();     ///< RMS error per body axis [m/s]
  double truth_forward = 0.0;  ///< mean true forward velocity over the compared intervals
  double legs_forward = 0.0;   ///< mean forward velocity the legs gave [m/s]
  /// legs_forward / truth_forward [-]; NaN (null in summary.json, left out of the means) when
  /// the truth did not move forward, as in a run stalled for minutes, rocking in place.
  double forward_ratio() const {
    return truth_forward > kMovedForward ? legs_forward / truth_forward
                                         : std::numeric_limits<double>::quiet_NaN();
  }
  /// The least mean forward speed that makes the ratio meaningful [m/s]: about a tenth of
  /// the slowest set's mean speed (the testbed's non-adaptive set, 0.106 m/s).
  static constexpr double kMovedForward = 0.01;
};

/// Fed every tick with the true pose and the feed's last leg velocity.
class LegVelocityCheck {
 public:
  /// One tick at robot time t: the true pose of B, and the feed's last queued leg velocity
  /// with the feed's count of them (a new count is a new velocity, whose interval ends now
  /// or earlier).
  void Tick(double t, const Pose3& X_WB_true, const vio::LegVelocity& last, std::uint64_t queued);
  /// The figures so far.
  LegVelocityFigures figures() const;

 private:
  struct Truth {
    double t;
    Pose3 X_WB;
  };
  /// The true pose at time t (the sample within half a millisecond), or nullptr.
  const Truth* TruthAt(double t) const;

  std::deque<Truth> truth_;  ///< the last seconds of the true pose, one sample per tick
  std::uint64_t seen_ = 0;   ///< the feed's count at the last velocity compared
  std::uint64_t checked_ = 0;
  Vec3 sum_ = Vec3::Zero();
  Vec3 sum_sq_ = Vec3::Zero();
  double sum_truth_x_ = 0.0;
  double sum_legs_x_ = 0.0;
};

}  // namespace weaver::experiments
