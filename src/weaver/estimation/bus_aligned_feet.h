#pragma once
/// The feet at one instant, from joint buses read at different instants.
///
/// Each servo bus reads its legs at its own rate and phase (sec 3.1: 50 Hz per bus; here the
/// second bus half a period after the first), so at a control tick the feet of one bus are
/// fresh and those of the other up to a bus period old. Differencing such foot positions tick
/// by tick (LegInertialOdometry) gives each foot its motion in bursts (two ticks' worth at its
/// bus's tick, none at the other's) and, where the set of feet on the ground changes, loses
/// part of it: on flat ground the legs' forward velocity came out 4 % short with the stagger
/// alone and 5.5 % with it and the encoders' rounding (docs/vio.md "The buses' stagger").
///
/// BusAlignedFeet keeps each foot's last two readings and hands the odometry every foot at
/// the instant tau of the oldest newest reading: the feet read at tau as read, the others
/// interpolated between their two readings that bracket tau, with the body attitude of tau
/// (interpolated between ticks). A foot is on the ground at tau when the gait had it in stance
/// at tau (the schedule of the tick at or before tau) and the readings found it loaded (both
/// readings, for an interpolated foot). The odometry therefore runs up to one bus period behind
/// the tick.
/// Feet whose reading is older than `max_age` are left out (a silent bus does not hold the
/// others back); readings without a stamp (non-finite) are taken as read at the tick.
/// No heap, no throw.

#include <array>
#include <limits>

#include "weaver/common/angles.h"
#include "weaver/estimation/leg_inertial_odometry.h"

namespace weaver::estimation {

/// One tick of foot readings.
struct FootReadings {
  double t = 0.0;                             ///< tick time [s]
  RollPitchYaw rpy_WB;                        ///< body attitude at the tick (IMU) [rad]
  std::array<double, kOdometryFeet> stamp{};  ///< when each foot's joints were read [s]
  std::array<Vec3, kOdometryFeet> p_BF{};     ///< foot tips in B from those readings [m]
  std::array<bool, kOdometryFeet> loaded{};   ///< loaded, by those readings
  std::array<bool, kOdometryFeet> stance{};   ///< in stance by the gait at the tick
};

/// See the file comment.
class BusAlignedFeet {
 public:
  /// `max_age`: a foot whose newest reading is older than this [s] is left out.
  explicit BusAlignedFeet(double max_age) : max_age_(max_age) {}

  /// Forgets every reading (after a reset of the odometry).
  void Reset();
  /// Takes one tick; returns true and fills `out` when the feet are known at an instant later
  /// than the last one handed out.
  bool Update(const FootReadings& r, LegInertialMeasurement* out);

 private:
  struct Reading {
    double stamp = 0.0;
    Vec3 p_BF = Vec3::Zero();
    bool loaded = false;
    bool valid = false;
  };
  struct Tick {
    double t = 0.0;
    RollPitchYaw rpy;
    std::array<bool, kOdometryFeet> stance{};
  };
  static constexpr int kTickHistory = 16;  ///< ticks of attitude and stance kept
  /// The attitude at time `tau`, interpolated between the ticks that bracket it, and the
  /// stance flags of the tick at or before it.
  void TickAt(double tau, RollPitchYaw* rpy, std::array<bool, kOdometryFeet>* stance) const;

  double max_age_;
  std::array<Reading, kOdometryFeet> newest_{};
  std::array<Reading, kOdometryFeet> before_{};
  std::array<Tick, kTickHistory> ticks_{};
  int tick_newest_ = -1;
  int tick_count_ = 0;
  double last_tau_ = -std::numeric_limits<double>::infinity();
};

}  // namespace weaver::estimation
