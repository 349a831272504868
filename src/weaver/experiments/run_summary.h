#pragma once
/// Result of one run (DESIGN.md `summary.json`), with JSON conversion.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "weaver/common/types.h"
#include "weaver/experiments/metrics.h"
#include "weaver/experiments/trajectory_error.h"
#include "weaver/model/leg_id.h"

namespace weaver::experiments {

/// How a run ended. kStopped and kInterrupted end robot runs: the backend's watchdog sat the
/// robot down, or SIGINT / SIGTERM did. kShortOfGoal: in simulation, the robot stopped at the
/// last waypoint by its own estimate while the truth was farther from it than the path
/// follower's circle of acceptance (the odometry's error, judged by the simulator's pose).
enum class RunOutcome { kFinished, kFell, kTimeout, kFailed, kStopped, kInterrupted, kShortOfGoal };
/// "finished", "fell", "timeout", "failed", "stopped", "interrupted" or "short_of_goal".
const char* OutcomeName(RunOutcome outcome);
/// The outcome of a run whose controller reached the last waypoint `goal_W` by its own
/// estimate, judged by the body's true position `p_WB`: kFinished within `acceptance_radius`
/// [m] of it, kShortOfGoal beyond.
RunOutcome JudgeFinish(const Vec2& p_WB, const Vec2& goal_W, double acceptance_radius);

/// Mean power of each term over a segment [W] (sim/power.h PowerBreakdown, ServoBusPower).
struct PowerTerms {
  double computers = 0.0;    ///< on-board PCs
  double peripherals = 0.0;  ///< cameras, IMU, bus adapters, network switch
  double electronics = 0.0;  ///< servo standby current
  double copper = 0.0;       ///< i^2 R in the servo motors
  double gear = 0.0;         ///< gearbox loss
  double mechanical = 0.0;   ///< positive joint output power
  double absorbed = 0.0;     ///< losses paid by the load while braking (subtracted)
  double regulator = 0.0;    ///< DC-DC conversion loss of the servo supply
  double total = 0.0;        ///< at the battery

  /// The single field list of the terms (summary.json and experiment.json "power_w"):
  /// `v(name, field)` for each term.
  template <class Self, class V>
  static void VisitFields(Self& self, V&& v) {
    v("computers", self.computers);
    v("peripherals", self.peripherals);
    v("electronics", self.electronics);
    v("copper", self.copper);
    v("gear", self.gear);
    v("mechanical", self.mechanical);
    v("absorbed", self.absorbed);
    v("regulator", self.regulator);
    v("total", self.total);
  }
};

/// Delivered torque of one joint type (the six servos of a JointId together) over a segment.
struct JointTorque {
  double mean = 0.0;  ///< mean |tau| over servos and time [N m]
  double rms = 0.0;   ///< RMS over servos and time [N m]
  double peak = 0.0;  ///< largest |tau| of any of the servos on any control tick [N m]
};

/// Shares of the phases with the foot's contact out of schedule (sim/diagnostics.h) [-].
struct ContactTiming {
  double late_liftoff = 0.0;     ///< of swing time: first half, foot still in contact
  double early_touchdown = 0.0;  ///< of swing time: second half, foot already in contact
  double late_touchdown = 0.0;   ///< of stance time: first half, no contact yet
  double early_liftoff = 0.0;    ///< of stance time: second half, contact already lost

  /// The single field list of the shares (summary.json and experiment.json "contact_timing").
  template <class Self, class V>
  static void VisitFields(Self& self, V&& v) {
    v("late_liftoff", self.late_liftoff);
    v("early_touchdown", self.early_touchdown);
    v("late_touchdown", self.late_touchdown);
    v("early_liftoff", self.early_liftoff);
  }
};

/// How stance feet used Coulomb's friction cone (sim/diagnostics.h "friction use") [-].
struct ConeUse {
  double mean = 0.0;       ///< |f_t| / (mu f_n) of the stance feet, weighted by their load
  double at_edge = 0.0;    ///< share of the stance load carried by feet at the cone's edge
  double edge_slip = 0.0;  ///< share of the stance slip made at the cone's edge

  /// The single field list (summary.json and experiment.json "cone_use").
  template <class Self, class V>
  static void VisitFields(Self& self, V&& v) {
    v("mean", self.mean);
    v("at_edge", self.at_edge);
    v("edge_slip", self.edge_slip);
  }
};

/// Simulator diagnostics of one segment or of the whole run (issue 9 item 6; criteria in
/// sim/diagnostics.h), with its power breakdown.
struct SegmentPhysics {
  std::string name;                 ///< segment name, or "total"
  int toe_strikes = 0;              ///< swing-phase collisions [-]
  int stumbles = 0;                 ///< stance feet losing the ground [-]
  int overload_trips = 0;           ///< servo Overload errors raised [-]
  double stance_slip_m = 0.0;       ///< foot slip in stance, summed over legs [m]
  double slip_speed = 0.0;          ///< mean slip speed of stance feet [m/s]
  double torque_limit_share = 0.0;  ///< share of servo time at the torque limit [-]
  double joint_torque_rms = 0.0;    ///< RMS of the delivered joint torques [N m]
  double speed_lost = 0.0;          ///< 1 - distance / nominal distance of (9) [-]
  double distance_m = 0.0;          ///< true progress along x in the segment [m]
  double time_s = 0.0;              ///< time spent in the segment [s]
  double stance_time_s = 0.0;       ///< leg-seconds in stance with contact [s]
  /// Contact out of the gait's schedule (sim/diagnostics.h), as shares of swing time (late
  /// lift-off, early touchdown) and of stance time (late touchdown, early lift-off) [-].
  ContactTiming contact_timing;
  /// Friction use of the stance feet: slip at the cone's edge is sliding, inside it creep.
  ConeUse cone_use;
  /// Delivered torque per joint type, JointId order (summary.json "torque_by_joint", keyed by
  /// kJointNames).
  std::array<JointTorque, kJointsPerLeg> torque_by_joint{};
  PowerTerms power_w;  ///< mean power per term [W]
};

/// How the feet were oriented over a run and how often the aligned orientation was out of
/// reach on a stance leg (issue 12; stack/controller.h SolveLegs).
struct AlignmentSummary {
  std::string foot_orientation = "aligned";  ///< inclination.foot_orientation
  std::uint64_t stance_ticks = 0;            ///< stance legs' ticks with the aligned orientation
  std::uint64_t fallback_ticks = 0;          ///< of those, not reached exactly (blend < 1)
  /// fallback_ticks / stance_ticks [%]; 0 without aligned stance ticks.
  double fallback_pct() const {
    return stance_ticks > 0
               ? 100.0 * static_cast<double>(fallback_ticks) / static_cast<double>(stance_ticks)
               : 0.0;
  }
};

/// The navigation pose against the ground truth over a run (summary.json "odometry";
/// trajectory_error.h). On ground-truth navigation, and on a robot without ground truth, it is
/// not evaluated and every figure is 0.
/// What the stereo-inertial odometry's front end made of the frames (vio::VioCounters), per
/// frame: summary.json odometry.front_end, present on `controller.odometry: vio` only.
struct VioFrontEndSummary {
  bool present = false;
  std::uint64_t frames = 0;        ///< stereo frames through the odometry
  std::uint64_t blind_frames = 0;  ///< of those, too few usable features
  double leg_factor_share = 0.0;   ///< share of the frames whose keyframe got a leg factor [-]
  double features = 0.0;           ///< features handed to the estimator per frame
  double tracked = 0.0;            ///< carried over from the previous frame, per frame
  double detected = 0.0;           ///< new, per frame
  double lost = 0.0;               ///< tracks KLT lost, per frame
  double rejected = 0.0;           ///< tracks dropped as outliers, per frame
  double stereo_matched = 0.0;     ///< share of the features with a left-right match [-]
  /// Refused left-right matches per frame, by reason (vio::FrameFeatures).
  double stereo_ambiguous = 0.0;
  double stereo_no_round_trip = 0.0;
  double stereo_refine_failed = 0.0;
  /// The legs' velocity factor against the truth (experiments/leg_velocity_check.h): how many
  /// were compared, mean error (legs minus truth) and RMS error per body axis [m/s], and the
  /// legs' mean forward velocity over the truth's [-].
  std::uint64_t leg_velocity_checked = 0;
  double leg_velocity_bias_forward = 0.0;
  double leg_velocity_bias_lateral = 0.0;
  double leg_velocity_bias_vertical = 0.0;
  double leg_velocity_rms_forward = 0.0;
  double leg_velocity_rms_lateral = 0.0;
  double leg_velocity_rms_vertical = 0.0;
  double leg_velocity_forward_ratio = 0.0;
  /// The estimator's own estimate of the legs' bias, mean over frames, per body axis [m/s]
  /// (vio.estimator.leg_bias_walk; 0 without the bias state): to set beside the measured one.
  double leg_bias_estimate_forward = 0.0;
  double leg_bias_estimate_lateral = 0.0;

  /// The single field list of summary.json odometry.front_end (names are part of the JSON
  /// contract): `v(name, field)` for each figure.
  template <class Self, class V>
  static void VisitFields(Self& self, V&& v) {
    v("frames", self.frames);
    v("blind_frames", self.blind_frames);
    v("leg_factor_share", self.leg_factor_share);
    v("features_per_frame", self.features);
    v("tracked_per_frame", self.tracked);
    v("detected_per_frame", self.detected);
    v("lost_per_frame", self.lost);
    v("rejected_per_frame", self.rejected);
    v("stereo_matched_share", self.stereo_matched);
    v("stereo_ambiguous_per_frame", self.stereo_ambiguous);
    v("stereo_no_round_trip_per_frame", self.stereo_no_round_trip);
    v("stereo_refine_failed_per_frame", self.stereo_refine_failed);
    v("leg_velocity_checked", self.leg_velocity_checked);
    v("leg_velocity_bias_forward_mps", self.leg_velocity_bias_forward);
    v("leg_velocity_bias_lateral_mps", self.leg_velocity_bias_lateral);
    v("leg_velocity_bias_vertical_mps", self.leg_velocity_bias_vertical);
    v("leg_bias_estimate_forward_mps", self.leg_bias_estimate_forward);
    v("leg_bias_estimate_lateral_mps", self.leg_bias_estimate_lateral);
    v("leg_velocity_rms_forward_mps", self.leg_velocity_rms_forward);
    v("leg_velocity_rms_lateral_mps", self.leg_velocity_rms_lateral);
    v("leg_velocity_rms_vertical_mps", self.leg_velocity_rms_vertical);
    v("leg_velocity_forward_ratio", self.leg_velocity_forward_ratio);
  }
};

struct OdometrySummary {
  /// Pose source judged (kOdometrySourceNames, or "vio-beside-ground-truth": the VIO run beside
  /// ground-truth navigation, controller.vio_beside_truth).
  std::string source = "ground-truth";
  bool evaluated = false;  ///< whether the figures below were measured
  std::string note;        ///< why they were not ("" when evaluated)
  /// drift_pct: final horizontal error / distance walked [%] (DESIGN.md); ATE after posyaw
  /// alignment, RPE over 1 m, yaw drift; distance_m is the ground truth's path length.
  TrajectoryErrors errors;
  VioFrontEndSummary front_end;  ///< controller.odometry: vio only
};

/// One fault the supervisor detected (summary.json "fault_events"; stack/supervisor.h).
struct FaultEventSummary {
  std::string detection;  ///< stack::DetectionName
  std::string response;   ///< stack::ResponseName
  double t_s = 0.0;       ///< robot clock when detected [s]
  int where = -1;         ///< bus, servo (JointIndex) or leg (paper number); -1 none
};

/// One fault the scenario injected and what the robot made of it (summary.json
/// "injected_faults").
struct InjectedFaultSummary {
  std::string kind;          ///< stack::FaultKindName
  std::string segment;       ///< segment that started it ("" = by time)
  int target = 0;            ///< bus, servo or leg, by kind
  double magnitude = 0.0;    ///< by kind
  double duration_s = 0.0;   ///< scheduled length [s] (-1: to the end)
  double started_s = -1.0;   ///< robot clock when it began [s] (-1: never reached)
  double ended_s = -1.0;     ///< when it ended [s] (-1: lasted to the end of the run)
  bool detected = false;     ///< a matching detection came while it was active
  std::string detected_as;   ///< the first such detection
  double reaction_s = -1.0;  ///< detection time minus start [s] (-1: not detected)
  std::string response;      ///< what the controller did ("safe_stop" if it stopped for it)
  /// When the response began, after the start [s]: the safe stop or the fallback may come
  /// after the first detection (-1: not detected).
  double response_s = -1.0;
  bool mandates_stop = false;  ///< the fault leaves no safe way to go on (stack::MandatesStop)
};

/// The loose stones' sleeping over one run (sim/stone_sleep.h; summary.json "stones", present
/// on courses with stones).
struct StoneSummary {
  int count = 0;              ///< loose stones on the course
  double asleep_share = 0.0;  ///< share of the stone-time spent asleep [-]
  std::uint64_t sleeps = 0;   ///< times a stone fell asleep
  std::uint64_t wakes = 0;    ///< times a stone woke
};

/// summary.json of one run (DESIGN.md keys).
struct RunSummary {
  std::string scenario;                      ///< course name
  std::string mode;                          ///< adaptation mode
  int seed = 0;                              ///< run seed
  std::uint32_t terrain_seed = 0;            ///< seed the relief and grass were drawn from
  bool terrain_from_run_seed = false;        ///< true: the run seed drew the terrain; false: fixed
  RunOutcome outcome = RunOutcome::kFailed;  ///< how the run ended
  std::string message;                       ///< why it ended (fall rule, MuJoCo warning, ...)
  double time_s = 0.0;                       ///< simulated time [s]
  double distance_m = 0.0;                   ///< progress along x from the start [m]
  double cot_mean = 0.0;                     ///< (23) over the course part walked
  double velocity_mean = 0.0;                ///< distance / time [m/s]
  OdometrySummary odometry;                  ///< navigation pose error against the ground truth
  std::vector<SegmentMetrics> segments;      ///< per-segment metrics (23)-(24)
  /// Simulator diagnostics and power per segment (same order as segments) and in total; empty
  /// for runs that have none (summary.json "physics").
  std::vector<SegmentPhysics> physics;
  SegmentPhysics physics_total;
  AlignmentSummary alignment;  ///< foot orientation and its fallback rate
  /// Faults detected by the controller's supervisor, in order.
  std::vector<FaultEventSummary> fault_events;
  /// Faults injected by the scenario's `faults:` section.
  std::vector<InjectedFaultSummary> injected_faults;
  std::string safe_stop_reason;  ///< detection that stopped the robot ("" = none)
  double safe_stop_s = -1.0;     ///< when the safe stop began [s] (-1: none)
  /// Controller fault counters, by name.
  std::vector<std::pair<std::string, long>> faults;
  /// Labels of approximations in force during the run.
  std::vector<std::string> approximations;
  StoneSummary stones;       ///< the loose stones' sleeping (count 0: no stones)
  double wall_time_s = 0.0;  ///< wall time of the run [s]

  /// The last waypoint was reached.
  bool finished() const { return outcome == RunOutcome::kFinished; }
  /// The robot fell.
  bool fell() const { return outcome == RunOutcome::kFell; }
};

/// summary.json's "injected_faults" list as JSON text (also read by the fault table).
std::string InjectedFaultsJson(const std::vector<InjectedFaultSummary>& faults);

/// Serialises to the summary.json text.
std::string ToJson(const RunSummary& summary);
/// Parses summary.json text; throws std::runtime_error on malformed input.
RunSummary RunSummaryFromJson(const std::string& text);

}  // namespace weaver::experiments
