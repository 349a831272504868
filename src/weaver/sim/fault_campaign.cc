#include "weaver/sim/fault_campaign.h"

#include <yaml-cpp/yaml.h>

#include <set>

#include "weaver/common/config.h"
#include "weaver/common/yaml_text.h"
#include "weaver/sim/scenario.h"

namespace weaver::sim {

namespace {

bool SafeName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string CourseText(const std::string& name_or_path) {
  const std::string_view builtin = BuiltinScenarioText(name_or_path);
  if (!builtin.empty()) return std::string(builtin);
  return ReadConfigFileText(name_or_path);
}

}  // namespace

FaultCampaignFile ParseFaultCampaign(const std::string& text, const std::string& source) {
  if (const std::string why = NotTextReason(text); !why.empty()) {
    throw ConfigError(source, {"not a fault campaign file: " + why});
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(
        source, {"YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg});
  }
  if (!root.IsMap())
    throw ConfigError(source, {"top level must be a mapping {scenario, mode, cases}"});
  std::vector<std::string> problems;
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    if (key != "scenario" && key != "mode" && key != "cases") {
      problems.push_back(key + ": unknown key (expected scenario, mode, cases)");
    }
  }
  FaultCampaignFile file;
  for (const char* key : {"scenario", "mode"}) {
    if (!root[key].IsDefined() || !root[key].IsScalar()) {
      problems.push_back(std::string(key) + ": missing, or not a string");
    }
  }
  if (!problems.empty()) throw ConfigError(source, problems);
  file.scenario = root["scenario"].Scalar();
  file.mode = root["mode"].Scalar();
  YAML::Node course;
  try {
    course = YAML::Load(CourseText(file.scenario));
  } catch (const ConfigError&) {
    throw ConfigError(source, {"scenario: value '" + file.scenario +
                               "' is not a built-in course or a readable scenario file"});
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, {"scenario: '" + file.scenario + "' is not valid YAML: " + e.msg});
  }
  const YAML::Node cases = root["cases"];
  if (!cases.IsDefined() || !cases.IsSequence() || cases.size() == 0) {
    throw ConfigError(source, {"cases: expected a non-empty list of {name, faults}"});
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string path = "cases[" + std::to_string(i) + "]";
    const YAML::Node c = cases[i];
    if (!c.IsMap() || !c["name"].IsDefined() || !c["name"].IsScalar() || !c["faults"].IsDefined()) {
      problems.push_back(path + ": expected a mapping {name, faults}");
      continue;
    }
    for (const auto& entry : c) {
      const std::string key = entry.first.as<std::string>();
      if (key != "name" && key != "faults") problems.push_back(path + "." + key + ": unknown key");
    }
    const std::string name = c["name"].Scalar();
    if (!SafeName(name)) {
      problems.push_back(path + ".name: value '" + name +
                         "' must be 1-64 letters, digits, '_' or '-' (it names a directory)");
      continue;
    }
    if (!names.insert(name).second) {
      problems.push_back(path + ".name: value '" + name + "' is used by another case");
      continue;
    }
    YAML::Node scenario = YAML::Clone(course);
    scenario["faults"] = c["faults"];
    YAML::Emitter out;
    out << scenario;
    FaultCase fc{name, std::string(out.c_str()) + "\n"};
    try {
      ParseScenario(fc.scenario_text, source + " " + path);
    } catch (const ConfigError& e) {
      for (const auto& p : e.problems()) problems.push_back(path + " (" + name + "): " + p);
      continue;
    }
    file.cases.push_back(std::move(fc));
  }
  if (!problems.empty()) throw ConfigError(source, problems);
  return file;
}

}  // namespace weaver::sim
