#pragma once
/// Locomotion diagnostics from the simulator's ground truth, per course segment: what a
/// researcher needs to see why a gait is expensive or unstable on a terrain (issue 9 item 6).
///
/// Criteria, fixed before any run (docs/paper_to_code.md, "Simulator diagnostics"):
///   - toe strike: a foot touches the ground while its leg is in swing and less than
///     kToeStrikeSwingShare of the swing has elapsed (a collision, not the planned touchdown).
///   - stumble: a foot commanded in stance that has had ground contact in this stance loses it,
///     past kStumbleStanceShare of the stance, for at least kStumbleLossTime (it slid off an
///     edge or its support gave way). A foot that has not reached the ground yet (over a low
///     block) does not stumble.
///   - stance slip: horizontal speed of a foot in contact while its leg is in stance,
///     integrated over time [m].
///   - friction use: |f_t| / (mu f_n) of the stance feet in contact (sim/world.h FrictionUse),
///     weighted by their normal load: the share of the cone the stance load uses, the share of
///     the stance load carried by feet at the cone's edge (use at or above kConeEdgeUse), and
///     the share of the stance slip made at the edge. Slip at the edge is Coulomb's sliding:
///     the leg pushed along the ground harder than friction holds. Slip inside the cone is
///     creep of MuJoCo's soft contacts, a property of the model.
///   - time at the torque limit: servo-seconds with the duty saturated (ServoOutput::limited),
///     sampled once per control tick.
///   - overload trips: servos whose Overload error was raised (ServoState::overloaded).
///   - contact out of schedule: leg-seconds of a swing with the foot in contact (first half of
///     the swing: late lift-off; second half: early touchdown) and of a stance without contact
///     (first half: late touchdown; second half: early lift-off), the halves taken from the
///     gait's phase durations at the tick's stride frequency. A tripod whose swing feet land
///     early lifts its stance feet before their time and rocks the body between the two.
///   - speed lost: 1 - (distance travelled) / (distance the nominal speed of (9) would have
///     covered), the nominal speed being that of the executed body twist.

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "weaver/model/leg_id.h"
#include "weaver/sim/terrain.h"

namespace weaver::sim {

class World;

/// A contact onset before this share of the swing has elapsed is a toe strike [-] (chosen: the
/// swing Bezier's last fifth is its descent to the touchdown target).
inline constexpr double kToeStrikeSwingShare = 0.8;
/// Stance share after which a lost contact counts as a stumble [-] (chosen: skips late
/// touchdowns at the start of stance).
inline constexpr double kStumbleStanceShare = 0.2;
/// Contact loss of a stance foot that counts as a stumble [s] (chosen: five control ticks).
inline constexpr double kStumbleLossTime = 0.05;

/// Friction use at or above which a stance foot counts as at the edge of the cone [-] (chosen:
/// the elliptic cone's solver lands within a few per cent of 1 on a sliding contact,
/// FrictionUseTest.SlidingBlockSitsOnTheConeAndAHeldOneInsideIt).
inline constexpr double kConeEdgeUse = 0.95;

/// Totals of one segment (or of the whole course).
struct SegmentDiagnostics {
  std::string name;
  int toe_strikes = 0;             ///< swing-phase collisions [-]
  int stumbles = 0;                ///< stance feet losing ground (criterion above) [-]
  double stance_slip_m = 0.0;      ///< summed over legs [m]
  double stance_time_s = 0.0;      ///< leg-seconds in stance with contact [s]
  double stance_phase_s = 0.0;     ///< leg-seconds commanded in stance [s]
  double load_ns = 0.0;            ///< integral of the stance feet's normal load [N s]
  double friction_load_ns = 0.0;   ///< integral of their |f_t| / mu [N s]
  double edge_load_ns = 0.0;       ///< integral of the normal load of feet at the edge [N s]
  double edge_slip_m = 0.0;        ///< stance slip made at the cone's edge, summed over legs [m]
  double swing_phase_s = 0.0;      ///< leg-seconds commanded in swing [s]
  double late_liftoff_s = 0.0;     ///< swing, first half, foot in contact [s]
  double early_touchdown_s = 0.0;  ///< swing, second half, foot in contact [s]
  double late_touchdown_s = 0.0;   ///< stance, first half, no contact [s]
  double early_liftoff_s = 0.0;    ///< stance, second half, no contact [s]
  double torque_limit_s = 0.0;     ///< servo-seconds at the torque limit [s]
  double servo_time_s = 0.0;       ///< servo-seconds observed (30 x time) [s]
  double torque_sq_s = 0.0;        ///< integral of the squared delivered servo torque [N^2 m^2 s]
  /// Per joint type (JointId order, the six servos of a type together): integrals of |tau| and
  /// tau^2 of the delivered torque over time [N m s, N^2 m^2 s], and the largest |tau| of any
  /// servo of the type on any control tick [N m] (issue 12: which joint carries a slope).
  std::array<double, kJointsPerLeg> torque_abs_s_by_type{};
  std::array<double, kJointsPerLeg> torque_sq_s_by_type{};
  std::array<double, kJointsPerLeg> torque_peak_by_type{};
  int overload_trips = 0;           ///< Overload errors raised [-]
  double time_s = 0.0;              ///< time spent in the segment [s]
  double distance_m = 0.0;          ///< true displacement along the course (x) [m]
  double nominal_distance_m = 0.0;  ///< integral of the nominal speed of (9) [m]
  /// Mean slip speed of stance feet [m/s].
  double slip_speed() const { return stance_time_s > 0.0 ? stance_slip_m / stance_time_s : 0.0; }
  /// Load-weighted friction use of the stance feet [-].
  double friction_use() const { return load_ns > 0.0 ? friction_load_ns / load_ns : 0.0; }
  /// Share of the stance load carried by feet at the cone's edge [-].
  double cone_edge_share() const { return load_ns > 0.0 ? edge_load_ns / load_ns : 0.0; }
  /// Share of the stance slip made at the cone's edge [-]; 0 without slip.
  double edge_slip_share() const { return stance_slip_m > 0.0 ? edge_slip_m / stance_slip_m : 0.0; }
  /// Share of swing time (late lift-off, early touchdown) or of stance time (late touchdown,
  /// early lift-off) with the foot's contact out of schedule [-]; 0 without such time.
  double swing_share(double s) const { return swing_phase_s > 0.0 ? s / swing_phase_s : 0.0; }
  double stance_share(double s) const { return stance_phase_s > 0.0 ? s / stance_phase_s : 0.0; }
  /// Share of servo time at the torque limit [-].
  double torque_limit_share() const {
    return servo_time_s > 0.0 ? torque_limit_s / servo_time_s : 0.0;
  }
  /// RMS over servos and time of the delivered joint torque [N m].
  double torque_rms() const {
    return servo_time_s > 0.0 ? std::sqrt(torque_sq_s / servo_time_s) : 0.0;
  }
  /// Mean |tau| over the six servos of joint type `j` and time [N m].
  double torque_mean_of_type(int j) const {
    return servo_time_s > 0.0
               ? torque_abs_s_by_type[static_cast<std::size_t>(j)] / (servo_time_s / kJointsPerLeg)
               : 0.0;
  }
  /// RMS over the six servos of joint type `j` and time [N m].
  double torque_rms_of_type(int j) const {
    return servo_time_s > 0.0 ? std::sqrt(torque_sq_s_by_type[static_cast<std::size_t>(j)] /
                                          (servo_time_s / kJointsPerLeg))
                              : 0.0;
  }
  /// 1 - distance / nominal distance [-]; 0 when the nominal distance is 0.
  double speed_lost() const {
    return nominal_distance_m > 0.0 ? 1.0 - distance_m / nominal_distance_m : 0.0;
  }
};

/// What the controller side tells the accumulator each control tick.
struct DiagnosticsInput {
  PerLeg<bool> stance{};       ///< commanded phase per leg (true: stance)
  double f_stride = 1.0;       ///< stride frequency in use [Hz]
  double duty_factor = 0.5;    ///< beta of the gait [-]
  double nominal_speed = 0.0;  ///< |v| of the executed body twist, (9) with zeta = 1 [m/s]
};

/// Accumulates SegmentDiagnostics per terrain segment. Allocates only in the constructor.
class Diagnostics {
 public:
  explicit Diagnostics(const Terrain& terrain);

  /// One control tick of length dt [s] after World::Step. Ticks outside the course count
  /// toward the total only.
  void Update(const World& world, const DiagnosticsInput& input, double dt);

  const std::vector<SegmentDiagnostics>& segments() const { return segments_; }
  const SegmentDiagnostics& total() const { return total_; }
  /// Over the whole run, per servo (JointIndex order): time at the torque limit [s] and
  /// Overload errors raised [-].
  const std::array<double, kNumJoints>& torque_limit_s_by_joint() const { return limit_s_; }
  const std::array<int, kNumJoints>& overload_trips_by_joint() const { return trips_; }

 private:
  void Add(int segment, const SegmentDiagnostics& delta);

  const Terrain* terrain_;
  std::vector<SegmentDiagnostics> segments_;
  SegmentDiagnostics total_;
  PerLeg<bool> was_stance_{};
  PerLeg<bool> was_contact_{};
  PerLeg<double> phase_start_{};  ///< time the current phase began [s]
  PerLeg<double> lost_since_{};   ///< time a stance foot lost contact, or < 0 [s]
  PerLeg<bool> stumbling_{};      ///< a stumble of this stance was counted
  PerLeg<bool> supported_{};      ///< the foot has had contact during this stance
  std::vector<bool> was_overloaded_;
  std::array<double, kNumJoints> limit_s_{};
  std::array<int, kNumJoints> trips_{};
  double time_ = 0.0;
  double last_x_ = 0.0;
  bool started_ = false;
};

}  // namespace weaver::sim
