#pragma once
/// A fault campaign file (issue 14, `weaver experiment --faults FILE`): one course, one
/// adaptation mode, and named cases, each a `faults:` list as in a scenario file. Every case
/// becomes a scenario (the course with that faults section) that is validated like any other.
///
///   scenario: grass            # built-in course name or scenario file path
///   mode: combined             # adaptation mode of every run
///   cases:
///     - name: camera_blackout
///       faults: [{kind: camera_blackout, segment: B, duration: 10}]

#include <string>
#include <vector>

namespace weaver::sim {

/// One case: its name and the scenario text (the course plus its faults).
struct FaultCase {
  std::string name;
  std::string scenario_text;
};

/// A parsed campaign file.
struct FaultCampaignFile {
  std::string scenario;  ///< the course as named in the file
  std::string mode;      ///< adaptation mode
  std::vector<FaultCase> cases;
};

/// Parses a campaign file strictly; throws ConfigError naming `source`, the key and the value
/// (unknown or missing keys, duplicate or unsafe case names, and every problem of a case's
/// scenario, prefixed with the case).
FaultCampaignFile ParseFaultCampaign(const std::string& text, const std::string& source);

}  // namespace weaver::sim
