#pragma once
/// What summary.json says about faults (issue 14): the supervisor's detections, the safe stop,
/// and for every injected fault whether and how fast it was detected and what was done.

#include <string>
#include <vector>

#include "weaver/experiments/run_summary.h"
#include "weaver/stack/controller.h"
#include "weaver/stack/fault_injector.h"

namespace weaver::experiments {

/// Fills summary->fault_events, safe_stop_* and (with `injections`, whose i-th entry was
/// started by segment `segments[i]`, "" by time) injected_faults.
void AddFaultSummary(const stack::Controller& controller,
                     const std::vector<stack::Injection>* injections,
                     const std::vector<std::string>& segments, RunSummary* summary);

}  // namespace weaver::experiments
