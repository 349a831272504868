#include "weaver/experiments/campaign.h"

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "weaver/adaptation/adaptation.h"
#include "weaver/common/config.h"
#include "weaver/experiments/aggregate.h"
#include "weaver/experiments/commands.h"
#include "weaver/experiments/ellipsoid_analysis.h"
#include "weaver/experiments/fault_table.h"
#include "weaver/experiments/report.h"
#include "weaver/experiments/run_summary.h"
#include "weaver/experiments/slope_table.h"
#include "weaver/experiments/text_file.h"
#include "weaver/experiments/timeseries.h"
#include "weaver/experiments/view_command.h"
#include "weaver/experiments/weaver_config.h"
#include "weaver/model/robot_model.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/terrain.h"

namespace weaver::experiments {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// An id is used as a directory name: letters, digits, '-', '_', '.', not starting with '.'.
bool SafeId(const std::string& id) {
  if (id.empty() || id.size() > 200 || id.front() == '.') return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

json EntryToJson(const CampaignEntry& e) {
  return {{"id", e.id},
          {"set", e.set},
          {"scenario", e.scenario},
          {"mode", e.mode},
          {"seed", e.seed},
          {"fixed_terrain", e.fixed_terrain},
          {"config", e.config_path},
          {"overrides", e.overrides},
          {"max_time_s", e.max_time_s}};
}

/// Reads key `key` of `j` as T, collecting a problem naming `path` when absent or mistyped.
template <class T>
T Get(const json& j, const std::string& key, const std::string& path,
      std::vector<std::string>* problems, T fallback = T{}) {
  if (!j.is_object() || !j.contains(key)) {
    problems->push_back(path + key + ": missing");
    return fallback;
  }
  try {
    return j.at(key).get<T>();
  } catch (const json::exception&) {
    std::string value = j.at(key).dump();
    if (value.size() > 60) value = value.substr(0, 57) + "...";
    problems->push_back(path + key + ": value " + value + " has the wrong type");
    return fallback;
  }
}

CampaignEntry EntryFromJson(const json& j, const std::string& path,
                            std::vector<std::string>* problems) {
  CampaignEntry e;
  e.id = Get<std::string>(j, "id", path, problems);
  e.set = Get<std::string>(j, "set", path, problems);
  e.scenario = Get<std::string>(j, "scenario", path, problems);
  e.mode = Get<std::string>(j, "mode", path, problems);
  e.seed = Get<int>(j, "seed", path, problems, 1);
  if (j.is_object() && j.contains("fixed_terrain")) {
    e.fixed_terrain = Get<bool>(j, "fixed_terrain", path, problems, false);
  }
  e.config_path = Get<std::string>(j, "config", path, problems);
  e.overrides = Get<std::vector<std::string>>(j, "overrides", path, problems);
  e.max_time_s = Get<double>(j, "max_time_s", path, problems);
  if (!e.id.empty() && !SafeId(e.id)) {
    problems->push_back(path + "id: value '" + e.id +
                        "' is not usable as a directory name (letters, digits, - _ .)");
  }
  if (!adaptation::ParseMode(e.mode) && !e.mode.empty()) {
    problems->push_back(path + "mode: value '" + e.mode + "' is not an adaptation mode");
  }
  if (e.max_time_s < 0.0) {
    problems->push_back(path + "max_time_s: value " + std::to_string(e.max_time_s) +
                        " must be >= 0");
  }
  for (const auto& o : e.overrides) {
    if (o.find('=') == std::string::npos) {
      problems->push_back(path + "overrides: value '" + o + "' is not of the form key=value");
    }
  }
  return e;
}

/// Segments of the course of a campaign (from its first entry's scenario).
std::vector<SegmentSpan> CampaignSegments(const Campaign& campaign) {
  std::vector<SegmentSpan> spans;
  if (campaign.entries.empty()) return spans;
  const sim::Terrain terrain =
      sim::BuildTerrain(sim::LoadScenario(campaign.entries.front().scenario));
  for (const auto& seg : terrain.segments) spans.push_back({seg.name, seg.x_begin, seg.x_end});
  return spans;
}

/// Reads an entry's results into a record (and its timeseries for the report).
RunRecord CollectEntry(const fs::path& dir, const CampaignEntry& entry, EntryState state,
                       std::vector<ReportRun>* report_runs) {
  RunRecord r{entry.set, entry.seed, EntryDir(dir, entry).string(), std::nullopt, ""};
  if (state == EntryState::kMissing) {
    r.error = "missing (not run, still running, or interrupted)";
    return r;
  }
  if (state == EntryState::kFailed) r.error = EntryError(dir, entry);
  const fs::path summary = EntryDir(dir, entry) / "summary.json";
  if (!fs::exists(summary)) return r;
  try {
    r.summary = RunSummaryFromJson(ReadText(summary));
    const fs::path ts = EntryDir(dir, entry) / "timeseries.csv";
    if (fs::exists(ts)) {
      report_runs->push_back(
          {entry.set, entry.seed, r.summary->finished(), Timeseries::FromCsv(ReadText(ts))});
    }
  } catch (const std::exception& e) {
    r.summary.reset();
    r.error = std::string("unreadable results: ") + e.what();
  }
  return r;
}

/// The report's notes: what the results are, and every approximation the runs labelled.
std::vector<std::string> ReportNotes(const std::vector<RunRecord>& records,
                                     const std::string& note) {
  std::vector<std::string> notes = {"Simulation (MuJoCo), not the physical robot."};
  std::set<std::string> seen;
  for (const auto& r : records) {
    if (!r.summary) continue;
    for (const auto& a : r.summary->approximations) {
      if (seen.insert(a).second) notes.push_back(a);
    }
  }
  if (!note.empty()) notes.push_back(note);
  return notes;
}

/// The course of a campaign as the slope table reads it (from its first entry's scenario).
std::vector<SlopeSegment> CampaignSlopeSegments(const Campaign& campaign) {
  if (campaign.entries.empty()) return {};
  return SlopeSegmentsOf(sim::LoadScenario(campaign.entries.front().scenario));
}

/// On a course with ramps, the sec 3.2 analysis along a stance stroke for each set's foot
/// orientation law (its config with its overrides), up a slope of 0, 20 and 30 deg; written to
/// DIR/force_ellipsoid.json. Empty elsewhere.
std::vector<StrokeAnalysis> WriteStrokeAnalysis(const fs::path& dir, const Campaign& campaign,
                                                const std::vector<SlopeSegment>& course,
                                                StrokeRequest* request) {
  if (std::none_of(course.begin(), course.end(),
                   [](const SlopeSegment& s) { return s.is_ramp(); })) {
    return {};
  }
  std::optional<model::RobotModel> model;
  for (const std::string& set : campaign.sets) {
    for (const CampaignEntry& e : campaign.entries) {
      if (e.set != set) continue;
      const WeaverConfig config = LoadWeaverConfig(e.config_path, e.overrides);
      request->variants.push_back(
          {set, config.stack.inclination, config.stack.controller.inclination_enabled});
      if (!model) {
        model.emplace(config.stack.robot);
        request->stroke_half_length = 0.5 * config.stack.gait.max_stride_length;
      }
      break;
    }
  }
  if (!model) return {};
  request->slopes_deg = {0.0, 20.0, 30.0};
  request->profile = "up";
  std::vector<StrokeAnalysis> strokes = AnalyseStanceStrokes(*model, *request);
  WriteAtomically(dir / "force_ellipsoid.json", StrokeAnalysesToJson(strokes, *request));
  return strokes;
}

void WriteReport(const fs::path& dir, const Campaign& campaign, const std::string& json_text,
                 std::vector<ReportRun> runs, const std::vector<RunRecord>& records,
                 const std::vector<std::string>& notes, const std::vector<SlopeSegment>& course) {
  ReportInput input;
  input.title = "Weaver experiment: " + campaign.scenario;
  input.experiment_json = json_text;
  input.segments = CampaignSegments(campaign);
  input.runs = std::move(runs);
  const WeaverConfig config = LoadWeaverConfig(campaign.config_path);
  input.mass = model::RobotModel(config.stack.robot).total_mass();
  const auto& a = config.stack.adaptation;
  input.ranges = {a.c_virt_min,   a.c_virt_max,   a.f_stride_min,
                  a.f_stride_max, a.h_stride_min, a.h_stride_max};
  input.notes = notes;
  // Each run's viewer page and a picture of the robot per segment (issue 15).
  if (!campaign.entries.empty()) {
    AddRunMediaToReport(dir.string(), records, campaign.baseline, config,
                        campaign.entries.front().scenario, &input);
  }
  input.strokes = WriteStrokeAnalysis(dir, campaign, course, &input.stroke_request);
  WriteAtomically(dir / "report.html", BuildReportHtml(input));
}

}  // namespace

const char* EntryStateName(EntryState state) {
  switch (state) {
    case EntryState::kMissing:
      return "missing";
    case EntryState::kFinished:
      return "finished";
    case EntryState::kFailed:
      return "failed";
  }
  return "unknown";
}

Campaign MakeExperimentCampaign(const std::string& scenario_arg, const std::string& scenario_name,
                                const std::vector<std::string>& modes, int runs, int seed0,
                                const std::string& baseline, const std::string& config_path,
                                double max_time_s) {
  Campaign c;
  c.kind = "experiment";
  c.scenario = scenario_name;
  c.baseline = baseline;
  c.sets = modes;
  c.runs_per_set = runs;
  // Paths are made absolute so that a task started elsewhere (a cluster node) finds them.
  const auto absolute = [](const std::string& p) {
    return p.empty() || !fs::exists(p) ? p : fs::absolute(p).lexically_normal().string();
  };
  c.config_path = absolute(config_path);
  for (const auto& mode : modes) {
    for (int i = 0; i < runs; ++i) {
      CampaignEntry e;
      e.seed = seed0 + i;
      e.set = mode;
      e.mode = mode;
      e.id = mode + "-seed" + std::to_string(e.seed);
      e.scenario = absolute(scenario_arg);
      e.config_path = c.config_path;
      e.max_time_s = max_time_s;
      c.entries.push_back(std::move(e));
    }
  }
  return c;
}

std::string CampaignToJson(const Campaign& c) {
  json entries = json::array();
  for (const auto& e : c.entries) entries.push_back(EntryToJson(e));
  const json j = {
      {"version", kManifestVersion}, {"kind", c.kind},    {"scenario", c.scenario},
      {"baseline", c.baseline},      {"sets", c.sets},    {"runs_per_set", c.runs_per_set},
      {"config", c.config_path},     {"entries", entries}};
  return j.dump(2) + "\n";
}

Campaign CampaignFromJson(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw ConfigError(source, {std::string("not valid JSON: ") + e.what()});
  }
  std::vector<std::string> problems;
  const int version = Get<int>(j, "version", "", &problems, -1);
  if (version != kManifestVersion && problems.empty()) {
    throw ConfigError(
        source, {"version: value " + std::to_string(version) +
                 " is not the supported manifest version " + std::to_string(kManifestVersion)});
  }
  Campaign c;
  c.kind = Get<std::string>(j, "kind", "", &problems);
  if (c.kind != "experiment" && c.kind != "sweep" && c.kind != "faults" && !c.kind.empty()) {
    problems.push_back("kind: value '" + c.kind + "' is not one of {experiment, sweep, faults}");
  }
  c.scenario = Get<std::string>(j, "scenario", "", &problems);
  c.baseline = Get<std::string>(j, "baseline", "", &problems);
  c.sets = Get<std::vector<std::string>>(j, "sets", "", &problems);
  c.runs_per_set = Get<int>(j, "runs_per_set", "", &problems);
  c.config_path = Get<std::string>(j, "config", "", &problems);
  if (j.is_object() && j.contains("entries") && j["entries"].is_array()) {
    std::set<std::string> ids;
    for (std::size_t i = 0; i < j["entries"].size(); ++i) {
      const std::string path = "entries[" + std::to_string(i) + "].";
      CampaignEntry e = EntryFromJson(j["entries"][i], path, &problems);
      if (!e.id.empty() && !ids.insert(e.id).second) {
        problems.push_back(path + "id: value '" + e.id + "' is used twice");
      }
      c.entries.push_back(std::move(e));
    }
  } else {
    problems.push_back("entries: missing or not a list");
  }
  if (!problems.empty()) throw ConfigError(source, problems);
  return c;
}

void WriteManifest(const fs::path& dir, const Campaign& campaign) {
  std::error_code ec;
  fs::create_directories(dir / "runs", ec);
  if (ec)
    throw std::runtime_error("cannot create " + (dir / "runs").string() + ": " + ec.message());
  WriteAtomically(dir / "manifest.json", CampaignToJson(campaign));
}

Campaign ReadManifest(const fs::path& dir) {
  const fs::path path = dir / "manifest.json";
  if (!fs::exists(path)) {
    throw ConfigError(path.string(), {"no manifest.json: not a campaign directory"});
  }
  return CampaignFromJson(ReadText(path), path.string());
}

fs::path EntryDir(const fs::path& dir, const CampaignEntry& entry) {
  return dir / "runs" / entry.id;
}

std::vector<std::string> RunArguments(const fs::path& dir, const CampaignEntry& e) {
  std::vector<std::string> args = {"run",
                                   "--scenario",
                                   e.scenario,
                                   "--mode",
                                   e.mode,
                                   "--seed",
                                   std::to_string(e.seed),
                                   "--out",
                                   EntryDir(dir, e).string(),
                                   "--no-progress"};
  if (e.fixed_terrain) args.push_back("--fixed-terrain");
  if (!e.config_path.empty()) args.insert(args.end(), {"--config", e.config_path});
  if (e.max_time_s > 0) {
    std::ostringstream t;
    t << e.max_time_s;
    args.insert(args.end(), {"--max-time", t.str()});
  }
  for (const auto& o : e.overrides) args.insert(args.end(), {"--set", o});
  return args;
}

EntryState EntryStateOf(const fs::path& dir, const CampaignEntry& entry) {
  const fs::path code = EntryDir(dir, entry) / "exit_code";
  if (!fs::exists(code)) return EntryState::kMissing;
  std::string text = ReadText(code);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (text != "0") return EntryState::kFailed;
  try {
    RunSummaryFromJson(ReadText(EntryDir(dir, entry) / "summary.json"));
  } catch (const std::exception&) {
    return EntryState::kFailed;
  }
  return EntryState::kFinished;
}

std::string EntryError(const fs::path& dir, const CampaignEntry& entry) {
  const fs::path code = EntryDir(dir, entry) / "exit_code";
  if (!fs::exists(code)) return "";
  std::string text = ReadText(code);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  if (text == "0") {
    return fs::exists(EntryDir(dir, entry) / "summary.json") ? "" : "no readable summary.json";
  }
  if (text.rfind("signal", 0) == 0) return "run crashed (" + text + ")";
  return "run exited with code " + text + " (see run.log)";
}

std::vector<std::size_t> EntriesIn(const fs::path& dir, const Campaign& campaign,
                                   const std::vector<EntryState>& states) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < campaign.entries.size(); ++i) {
    const EntryState s = EntryStateOf(dir, campaign.entries[i]);
    if (std::find(states.begin(), states.end(), s) != states.end()) out.push_back(i);
  }
  return out;
}

void WriteExitCode(const fs::path& dir, const CampaignEntry& entry, int wait_status) {
  std::string text;
  if (WIFSIGNALED(wait_status)) {
    text = "signal " + std::to_string(WTERMSIG(wait_status));
  } else {
    text = std::to_string(WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 1);
  }
  std::error_code ec;
  fs::create_directories(EntryDir(dir, entry), ec);
  WriteAtomically(EntryDir(dir, entry) / "exit_code", text + "\n");
}

void ClearEntry(const fs::path& dir, const CampaignEntry& entry) {
  std::error_code ec;
  fs::remove_all(EntryDir(dir, entry), ec);
  fs::create_directories(EntryDir(dir, entry), ec);
}

CollectResult CollectCampaign(const fs::path& dir, const Campaign& campaign,
                              const std::string& note) {
  CollectResult result;
  std::vector<RunRecord> records;
  std::vector<ReportRun> report_runs;
  for (const auto& entry : campaign.entries) {
    const EntryState state = EntryStateOf(dir, entry);
    records.push_back(CollectEntry(dir, entry, state, &report_runs));
    if (state == EntryState::kFinished) ++result.finished;
    if (state == EntryState::kFailed)
      result.failed.push_back(entry.id + ": " + records.back().error);
    if (state == EntryState::kMissing) result.missing.push_back(entry.id);
  }
  if (campaign.kind == "faults") {
    std::vector<EntryState> states;
    for (const auto& entry : campaign.entries) states.push_back(EntryStateOf(dir, entry));
    WriteFaultReport(dir, campaign, records, states, note);
    return result;
  }
  if (campaign.kind != "experiment") return result;
  const std::vector<SlopeSegment> course = CampaignSlopeSegments(campaign);
  const std::string json_text = AggregateExperiment(
      campaign.scenario, campaign.runs_per_set, campaign.baseline, campaign.sets, records, course);
  WriteAtomically(dir / "experiment.json", json_text);
  WriteReport(dir, campaign, json_text, std::move(report_runs), records, ReportNotes(records, note),
              course);
  std::vector<std::string> segment_names;
  for (const auto& s : CampaignSegments(campaign)) segment_names.push_back(s.name);
  PrintExperimentTables(json_text, segment_names);
  return result;
}

}  // namespace weaver::experiments
