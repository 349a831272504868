#pragma once
/// Aggregation of the runs of an experiment into `experiment.json` (DESIGN.md): per mode the
/// CoT over the course, per segment CoT and roll/pitch variance, and reductions against the
/// baseline mode: CoT reduction and (24) S_roll, S_pitch.

#include <optional>
#include <string>
#include <vector>

#include "weaver/experiments/run_summary.h"

namespace weaver::experiments {

/// One run of an experiment, finished or not.
struct RunRecord {
  std::string mode;                   ///< adaptation mode of the run
  int seed = 0;                       ///< seed of the run
  std::string dir;                    ///< where the run wrote its results
  std::optional<RunSummary> summary;  ///< absent if the run crashed before writing it
  std::string error;                  ///< why there is no summary
};

struct SlopeSegment;  // slope_table.h

/// Builds the experiment.json text. Only runs that finished the course enter the CoT and
/// variance statistics; every run is listed with its outcome.
std::string AggregateExperiment(const std::string& scenario, int runs_per_mode,
                                const std::string& baseline, const std::vector<std::string>& modes,
                                const std::vector<RunRecord>& runs);
/// As above, with the slope table of each set (slope_table.h AddSlopeTables) for a course with
/// ramps.
std::string AggregateExperiment(const std::string& scenario, int runs_per_mode,
                                const std::string& baseline, const std::vector<std::string>& modes,
                                const std::vector<RunRecord>& runs,
                                const std::vector<SlopeSegment>& course);

}  // namespace weaver::experiments
