#pragma once
/// The table of a fault campaign (issue 14, `weaver experiment --faults FILE`): per case,
/// what was injected, detected, whether the robot stayed up, finished or stopped safely, and
/// what crashed or was lost, with the reaction times.

#include <filesystem>
#include <string>
#include <vector>

#include "weaver/experiments/aggregate.h"
#include "weaver/experiments/campaign.h"

namespace weaver::experiments {

/// faults.json text of a campaign from its run records (record i is entry i; `states` their
/// entry states). The sets are the cases.
std::string AggregateFaults(const Campaign& campaign, const std::vector<RunRecord>& records,
                            const std::vector<EntryState>& states);

/// The table of faults.json as Markdown (for stdout, faults.md and docs/results.md).
std::string FaultTableMarkdown(const std::string& faults_json);

/// Writes DIR/faults.json, DIR/faults.md and DIR/report.html and prints the table.
void WriteFaultReport(const std::filesystem::path& dir, const Campaign& campaign,
                      const std::vector<RunRecord>& records, const std::vector<EntryState>& states,
                      const std::string& note);

}  // namespace weaver::experiments
