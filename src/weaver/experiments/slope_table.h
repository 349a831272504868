#pragma once
/// The slope experiment's per-set table (issue 12 item 5): per run the highest slope crossed and
/// the figures over the slope segments every run crossed, then their mean and spread over the
/// runs of a set; and per slope segment, grouped by profile and angle, the same figures for the
/// torque and CoT against slope figure. Read from the runs' summary.json only (the source
/// figures are computed in the run: sim/diagnostics.h, metrics.h).

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "weaver/experiments/aggregate.h"
#include "weaver/experiments/run_summary.h"
#include "weaver/sim/scenario.h"

namespace weaver::experiments {

/// One segment of the course as the slope table sees it.
struct SlopeSegment {
  std::string name;
  /// "up", "down", "cross" or "ridge" for a slope segment (sim/scenario.h SlopeProfile), "level"
  /// for a flat one, "" for any other type.
  std::string profile;
  double angle_deg = 0.0;  ///< ramp inclination [deg]; 0 for level
  /// Counted as a slope for "highest slope crossed" and the common figures: up, down or cross
  /// with a positive angle.
  bool is_ramp() const {
    return angle_deg > 0.0 && (profile == "up" || profile == "down" || profile == "cross");
  }
};

/// The segments of `scenario` in course order, with their profile and angle.
std::vector<SlopeSegment> SlopeSegmentsOf(const sim::Scenario& scenario);

/// One run's figures over a group of segments it crossed. Combinations: CoT (23) of the union
/// (the segments' CoT weighted by their distance), torques and copper weighted by time, RMS
/// from the mean square, peaks and NESM minimum as the largest and lowest, slip summed.
struct SlopeFigures {
  int segments = 0;  ///< segments combined (0: none crossed, every figure NaN)
  double cot = 0.0;  ///< (23) [-]
  std::array<JointTorque, kJointsPerLeg> torque{};  ///< per joint type [N m]
  double copper_w = 0.0;                            ///< mean i^2 R loss of the 30 servos [W]
  double nesm_mean = 0.0;                           ///< [m]
  double nesm_min = 0.0;                            ///< [m]
  double slip_speed = 0.0;                          ///< stance slip / stance time [m/s]
  double slip_m = 0.0;                              ///< stance slip, summed over legs [m]
  double distance_m = 0.0;                          ///< progress over the segments [m]
};

/// The figures of `summary` over the segments named in `names` (those it did not cross are
/// skipped).
SlopeFigures CombineSegments(const RunSummary& summary, const std::vector<std::string>& names);

/// Largest angle of a ramp (SlopeSegment::is_ramp) the run crossed [deg]; 0 if none.
double HighestSlopeCrossed(const RunSummary& summary, const std::vector<SlopeSegment>& course);

/// Ramps crossed by every run of `sets` that wrote a summary (the like-for-like group of the
/// table), in course order.
std::vector<std::string> CommonRamps(const std::vector<RunRecord>& runs,
                                     const std::vector<std::string>& sets,
                                     const std::vector<SlopeSegment>& course);

/// experiment.json "slopes" (course and common ramps) and, per set, sets.SET.slopes:
/// `{runs, finished, fell, highest_slope_deg{mean, std, min, max, per_run}, common{...},
/// by_segment[{name, profile, angle_deg, runs, ...}]}` (keys in docs: report.cc's table). Does
/// nothing without a ramp in `course`.
void AddSlopeTables(const std::vector<RunRecord>& runs, const std::vector<std::string>& sets,
                    const std::vector<SlopeSegment>& course, nlohmann::json* experiment);

}  // namespace weaver::experiments
