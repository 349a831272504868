/// libFuzzer harness: the scenario reader (sim::ParseScenario) fed arbitrary text as a user's
/// scenario file. ParseScenario promises a ConfigError for every bad file; any other exception,
/// a crash, a hang or a sanitizer report is a finding, and so is a scenario it accepts that
/// breaks what the reader checks (a course of named segments with lengths in range).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>

#include "weaver/common/config.h"
#include "weaver/sim/scenario.h"

namespace {

// What every accepted scenario satisfies (scenario.h and the ranges in scenario.cc).
void CheckAccepted(const weaver::sim::Scenario& sc) {
  if (sc.segments.empty() || sc.waypoints.size() < 2) std::abort();
  if (!(sc.width >= 0.2 && sc.width <= 20.0)) std::abort();
  std::set<std::string> names;
  for (const weaver::sim::SegmentSpec& s : sc.segments) {
    if (!(s.length >= 0.05 && s.length <= 100.0) || !(s.friction > 0.0)) std::abort();
    if (!names.insert(s.name).second) std::abort();
    if (s.stones && s.stones->size_max < s.stones->size_min) std::abort();
  }
  if (!std::isfinite(sc.length())) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    CheckAccepted(weaver::sim::ParseScenario(text, "fuzz.yaml"));
  } catch (const weaver::ConfigError&) {
    // The promised error for a bad file.
  }
  return 0;
}
