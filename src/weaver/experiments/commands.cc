#include "weaver/experiments/commands.h"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "weaver/adaptation/adaptation.h"
#include "weaver/adaptation/calibration.h"
#include "weaver/experiments/aggregate.h"
#include "weaver/experiments/campaign.h"
#include "weaver/experiments/report.h"
#include "weaver/experiments/run.h"
#include "weaver/experiments/text_file.h"
#include "weaver/experiments/view_command.h"  // viewer pages and pictures (issue 15)
#include "weaver/experiments/weaver_config.h"
#include "weaver/sim/fault_campaign.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/terrain.h"

namespace weaver::experiments {

namespace fs = std::filesystem;

namespace {

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << text;
}

const std::vector<std::string> kAllModes = {"non-adaptive", "exteroceptive", "proprioceptive",
                                            "combined"};

std::vector<std::string> ParseModes(const std::string& list) {
  if (list == "all") return kAllModes;
  std::vector<std::string> modes;
  std::stringstream ss(list);
  std::string mode;
  while (std::getline(ss, mode, ',')) {
    if (!adaptation::ParseMode(mode)) {
      throw ConfigError("command line", {"--modes: value '" + mode +
                                         "' is not one of {all, non-adaptive, exteroceptive, "
                                         "proprioceptive, combined}"});
    }
    modes.push_back(mode);
  }
  if (modes.empty()) throw ConfigError("command line", {"--modes: empty list"});
  return modes;
}

void PrintTablesImpl(const std::string& json_text, const std::vector<std::string>& segments) {
  const auto j = nlohmann::json::parse(json_text);
  auto num = [](const nlohmann::json& v) { return v.is_null() ? std::nan("") : v.get<double>(); };
  const std::string baseline = j["baseline"].get<std::string>();
  std::printf("\n%s: %d runs per mode, baseline %s\n", j["scenario"].get<std::string>().c_str(),
              j["runs"].get<int>(), baseline.c_str());
  std::printf("%-16s %9s %8s %8s %6s %9s %14s\n", "mode", "finished", "CoT", "std", "fell",
              "v [m/s]", "CoT red. [%]");
  for (const auto& mode : j["modes"]) {
    const auto& set = j["sets"][mode.get<std::string>()];
    const double red = j["reductions"].contains(mode.get<std::string>())
                           ? num(j["reductions"][mode.get<std::string>()]["cot_pct"])
                           : std::nan("");
    std::printf("%-16s %4d / %-2d %8.2f %8.2f %6d %9.3f %14.2f\n", mode.get<std::string>().c_str(),
                set["finished"].get<int>(), set["attempted"].get<int>(), num(set["cot_mean"]),
                num(set["cot_std"]), set["fell"].get<int>(), num(set["velocity_mean"]), red);
  }
  for (const auto& [mode, red] : j["reductions"].items()) {
    std::printf("\n%s vs %s (paper Tables 3/4 style)\n", mode.c_str(), baseline.c_str());
    std::printf("%-8s %14s %10s %10s\n", "segment", "CoT red. [%]", "S_roll [%]", "S_pitch [%]");
    for (const auto& seg : segments) {
      if (!red["segments"].contains(seg)) continue;
      const auto& r = red["segments"][seg];
      std::printf("%-8s %14.2f %10.2f %10.2f\n", seg.c_str(), num(r["cot_pct"]), num(r["s_roll"]),
                  num(r["s_pitch"]));
    }
  }
}

std::atomic<bool> g_interrupted{false};
void OnInterrupt(int) { g_interrupted = true; }

}  // namespace

WeaverConfig LoadWeaverConfig(const std::string& path) {
  if (path.empty()) return WeaverConfig{};
  return LoadConfigFile<WeaverConfig>(path);
}

WeaverConfig LoadWeaverConfig(const std::string& path, const std::vector<std::string>& overrides) {
  if (overrides.empty()) return LoadWeaverConfig(path);
  if (path.empty()) return ApplyWeaverOverrides(WeaverConfig{}, overrides);
  return LoadConfigText<WeaverConfig>(
      ApplyConfigOverrides(ReadConfigFileText(path), overrides, "--set"), path + " with --set");
}

WeaverConfig ApplyWeaverOverrides(const WeaverConfig& base,
                                  const std::vector<std::string>& overrides) {
  if (overrides.empty()) return base;
  return LoadConfigText<WeaverConfig>(
      ApplyConfigOverrides(WeaverConfigYaml(base), overrides, "--set"),
      "built-in config with --set");
}

void PrintExperimentTables(const std::string& json_text, const std::vector<std::string>& segments) {
  PrintTablesImpl(json_text, segments);
}

std::string WeaverConfigYaml(const WeaverConfig& config) {
  return ConfigToYaml(config,
                      "# Weaver configuration: every parameter of the stack, the simulator and\n"
                      "# the runner. Paper values (Appendix A, Tables 1-2) and documented choices\n"
                      "# where the paper is silent (docs/paper_to_code.md). Loading is strict:\n"
                      "# every key is required. Regenerate with `weaver config`.\n\n");
}

int ConfigCommand(const std::string& config_path) {
  std::fputs(WeaverConfigYaml(LoadWeaverConfig(config_path)).c_str(), stdout);
  return 0;
}

namespace {

volatile std::sig_atomic_t g_run_signal = 0;
extern "C" void OnRunSignal(int signal) { g_run_signal = signal; }

// SIGINT and SIGTERM end the run after the current tick (its results are written); the
// previous handlers come back at the end.
class RunSignals {
 public:
  RunSignals() {
    g_run_signal = 0;
    int_ = std::signal(SIGINT, OnRunSignal);
    term_ = std::signal(SIGTERM, OnRunSignal);
  }
  ~RunSignals() {
    std::signal(SIGINT, int_);
    std::signal(SIGTERM, term_);
  }
  RunSignals(const RunSignals&) = delete;
  RunSignals& operator=(const RunSignals&) = delete;

 private:
  void (*int_)(int) = SIG_DFL;
  void (*term_)(int) = SIG_DFL;
};

}  // namespace

int RunCommand(const RunOptions& o) {
  const WeaverConfig config = LoadWeaverConfig(o.config_path, o.overrides);
  // Test hook: lets the end-to-end tests check that an experiment survives a crashing run.
  if (const char* crash = std::getenv("WEAVER_TEST_CRASH_SEED");
      crash != nullptr && std::atoi(crash) == o.seed) {
    std::abort();
  }
  RunRequest request;
  request.scenario = o.scenario;
  request.mode = o.mode;
  request.seed = o.seed;
  request.fixed_terrain = o.fixed_terrain;
  request.out_dir = o.out_dir;
  request.max_time_s = o.max_time_s;
  request.progress = o.progress;
  request.frames_dir = o.frames_dir;
  // Soak (issue 14 item 7).
  request.laps = o.laps;
  request.health_log = o.health_log;
  request.on_sample = o.on_sample;  // issue 15
  request.stop_signal = &g_run_signal;
  RunSignals signals;
  const RunSummary s = RunScenario(config, request);
  std::fprintf(stderr, "%s %s seed %d: %s (%s) after %.1f s, %.2f m, CoT %.2f, %.3f m/s\n",
               s.scenario.c_str(), s.mode.c_str(), s.seed, OutcomeName(s.outcome),
               s.message.c_str(), s.time_s, s.distance_m, s.cot_mean, s.velocity_mean);
  std::fprintf(stderr, "results in %s/{summary.json,timeseries.csv,config.yaml}\n",
               o.out_dir.c_str());
  // A signal's conventional shell status: 128 + its number (SIGINT 130, SIGTERM 143).
  if (s.outcome == RunOutcome::kInterrupted) return 128 + static_cast<int>(g_run_signal);
  return s.outcome == RunOutcome::kFailed ? 1 : 0;
}

namespace {

/// Checks the options that every way of starting a campaign shares.
void CheckCampaignOptions(const ExperimentOptions& o) {
  if (o.jobs < 1)
    throw ConfigError("command line",
                      {"--jobs: value " + std::to_string(o.jobs) + " must be >= 1"});
  if (o.backend != "local" && o.backend != "slurm") {
    throw ConfigError("command line",
                      {"--backend: value '" + o.backend + "' is not one of {local, slurm}"});
  }
  if (o.slurm.mem_mb < 1 || o.slurm.cpus_per_task < 1 || o.slurm.throttle < 0) {
    throw ConfigError("command line", {"--slurm-mem, --slurm-cpus must be >= 1 and "
                                       "--slurm-throttle >= 0"});
  }
}

/// One `--variant NAME:key=value[,key=value...]`.
struct Variant {
  std::string name;
  std::string mode;                    ///< from the key `mode`, or empty
  std::vector<std::string> overrides;  ///< config overrides "key.path=value"
};

/// Parses a --variant. A comma starts a new pair only when what follows it holds '=' before the
/// next comma, so list values such as `sim.physics.start_xy=[0.5,0]` stay whole.
Variant ParseVariant(const std::string& text) {
  const auto bad = [&text](const std::string& why) {
    return ConfigError("command line", {"--variant: value '" + text + "' " + why});
  };
  Variant v;
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) throw bad("is not NAME:key=value[,key=value...]");
  v.name = text.substr(0, colon);
  if (v.name.empty() ||
      v.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz"
                               "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") != std::string::npos) {
    throw bad("has a name that is not made of letters, digits, '_', '-' and '.'");
  }
  if (adaptation::ParseMode(v.name)) throw bad("has the name of an adaptation mode");
  std::vector<std::string> pairs;
  std::stringstream ss(text.substr(colon + 1));
  std::string piece;
  while (std::getline(ss, piece, ',')) {
    if (piece.find('=') == std::string::npos && !pairs.empty()) {
      pairs.back() += "," + piece;
    } else {
      pairs.push_back(piece);
    }
  }
  if (pairs.empty()) throw bad("sets nothing");
  for (const std::string& pair : pairs) {
    const std::size_t eq = pair.find('=');
    if (eq == std::string::npos || eq == 0) throw bad("has '" + pair + "', not key=value");
    if (pair.substr(0, eq) == "mode") {
      v.mode = pair.substr(eq + 1);
      if (!adaptation::ParseMode(v.mode)) {
        throw bad("has mode '" + v.mode +
                  "', not one of {non-adaptive, exteroceptive, proprioceptive, combined}");
      }
    } else {
      v.overrides.push_back(pair);
    }
  }
  return v;
}

/// Adds one set per variant to `c`: the same seeds, the global overrides then the variant's
/// (validated like --set; a bad one names the variant), its mode or `default_mode`.
void AddVariantSets(const ExperimentOptions& o, const std::vector<Variant>& variants,
                    const std::string& default_mode, Campaign* c) {
  for (const Variant& v : variants) {
    std::vector<std::string> overrides = o.overrides;
    overrides.insert(overrides.end(), v.overrides.begin(), v.overrides.end());
    try {
      LoadWeaverConfig(o.config_path, overrides);
    } catch (const ConfigError& e) {
      std::vector<std::string> problems;
      for (const std::string& p : e.problems())
        problems.push_back("--variant " + v.name + ": " + p);
      throw ConfigError(e.source(), problems);
    }
    const std::string mode = v.mode.empty() ? default_mode : v.mode;
    Campaign one = MakeExperimentCampaign(o.scenario, c->scenario, {mode}, o.runs, o.seed,
                                          c->baseline, o.config_path, o.max_time_s);
    for (CampaignEntry& e : one.entries) {
      e.set = v.name;
      e.id = v.name + "-seed" + std::to_string(e.seed);
      e.overrides = overrides;
      c->entries.push_back(std::move(e));
    }
    c->sets.push_back(v.name);
  }
}

/// The campaign of `weaver experiment --scenario S --modes ... [--variant ...] --runs N`.
Campaign ExperimentCampaign(const ExperimentOptions& o) {
  std::vector<Variant> variants;
  for (const std::string& text : o.variants) {
    variants.push_back(ParseVariant(text));
    for (std::size_t k = 0; k + 1 < variants.size(); ++k) {
      if (variants[k].name == variants.back().name) {
        throw ConfigError("command line",
                          {"--variant: name '" + variants.back().name + "' is used twice"});
      }
    }
  }
  const std::vector<std::string> modes = o.modes.empty() && !variants.empty()
                                             ? std::vector<std::string>{}
                                             : ParseModes(o.modes.empty() ? "all" : o.modes);
  if (o.runs < 1)
    throw ConfigError("command line",
                      {"--runs: value " + std::to_string(o.runs) + " must be >= 1"});
  const sim::Scenario scenario = sim::LoadScenario(o.scenario);  // validates early
  std::string baseline = o.baseline;
  if (baseline.empty() && modes.empty()) baseline = variants.front().name;
  if (baseline.empty()) baseline = scenario.name == "grass" ? "exteroceptive" : "non-adaptive";
  const bool baseline_is_variant =
      std::any_of(variants.begin(), variants.end(),
                  [&baseline](const Variant& v) { return v.name == baseline; });
  if (!baseline_is_variant && !adaptation::ParseMode(baseline)) {
    throw ConfigError("command line",
                      {"--baseline: value '" + baseline + "' is not a mode or a --variant name"});
  }
  LoadWeaverConfig(o.config_path, o.overrides);  // validate before anything runs
  Campaign c = MakeExperimentCampaign(o.scenario, scenario.name, modes, o.runs, o.seed, baseline,
                                      o.config_path, o.max_time_s);
  for (auto& e : c.entries) e.overrides = o.overrides;
  AddVariantSets(o, variants, modes.empty() ? "non-adaptive" : modes.front(), &c);
  if (std::find(c.sets.begin(), c.sets.end(), baseline) == c.sets.end()) {
    throw ConfigError("command line",
                      {"--baseline: value '" + baseline + "' is not among the sets"});
  }
  for (auto& e : c.entries) e.fixed_terrain = o.fixed_terrain;
  return c;
}

/// A fault campaign (`--faults FILE`): one set per case, its scenario written to
/// DIR/scenarios/CASE.yaml before anything runs.
Campaign FaultsCampaign(const ExperimentOptions& o) {
  const sim::FaultCampaignFile file =
      sim::ParseFaultCampaign(ReadConfigFileText(o.faults_path), o.faults_path);
  if (!adaptation::ParseMode(file.mode)) {
    throw ConfigError(o.faults_path, {"mode: value '" + file.mode +
                                      "' is not one of {non-adaptive, exteroceptive, "
                                      "proprioceptive, combined}"});
  }
  if (o.runs < 1)
    throw ConfigError("command line",
                      {"--runs: value " + std::to_string(o.runs) + " must be >= 1"});
  LoadWeaverConfig(o.config_path, o.overrides);  // validate before anything runs
  const fs::path dir = fs::absolute(o.out_dir);
  fs::create_directories(dir / "scenarios");
  Campaign c;
  c.kind = "faults";
  c.scenario = file.scenario;
  c.runs_per_set = o.runs;
  c.config_path = o.config_path.empty() ? "" : fs::absolute(o.config_path).string();
  for (const sim::FaultCase& fc : file.cases) {
    const fs::path scenario = dir / "scenarios" / (fc.name + ".yaml");
    WriteAtomically(scenario, "# Fault case '" + fc.name + "' of " + o.faults_path +
                                  " (written by weaver experiment --faults)\n" + fc.scenario_text);
    c.sets.push_back(fc.name);
    for (int k = 0; k < o.runs; ++k) {
      CampaignEntry e;
      e.set = fc.name;
      e.seed = o.seed + k;
      e.id = fc.name + "-seed" + std::to_string(e.seed);
      e.scenario = scenario.string();
      e.mode = file.mode;
      e.fixed_terrain = o.fixed_terrain;
      e.config_path = c.config_path;
      e.overrides = o.overrides;
      e.max_time_s = o.max_time_s;
      c.entries.push_back(e);
    }
  }
  c.baseline = c.sets.front();
  return c;
}

/// A user's manifest (`--manifest FILE`), validated entry by entry.
Campaign ManifestCampaign(const ExperimentOptions& o) {
  const fs::path path(o.manifest_path);
  if (!fs::exists(path)) throw ConfigError(o.manifest_path, {"file not found"});
  Campaign c = CampaignFromJson(ReadText(path), o.manifest_path);
  for (const auto& e : c.entries) sim::LoadScenario(e.scenario);
  return c;
}

/// Runs `indices` on the chosen backend. Returns true when they ran here (local), false when
/// they were handed to Slurm.
bool Execute(const fs::path& dir, const Campaign& c, const std::vector<std::size_t>& indices,
             const ExperimentOptions& o) {
  if (o.backend == "slurm") {
    const std::string job = SubmitSlurm(dir, c, indices, o.slurm);
    std::fprintf(stderr,
                 "submitted %zu runs as Slurm job array %s (script in %s/slurm/); when it has "
                 "run: weaver experiment --collect %s\n",
                 indices.size(), job.c_str(), dir.c_str(), dir.c_str());
    return false;
  }
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  RunLocal(dir, c, indices, o.jobs, &g_interrupted);
  return true;
}

/// Aggregates a campaign directory and reports what is not there; the exit code.
int Collect(const fs::path& dir, const Campaign& c) {
  const std::string note =
      g_interrupted ? "Interrupted: runs that had not finished are listed as missing." : "";
  const CollectResult r = CollectCampaign(dir, c, note);
  std::fprintf(stderr, "%zu of %zu runs have results\n", r.finished, c.entries.size());
  for (const auto& f : r.failed) std::fprintf(stderr, "  failed:  %s\n", f.c_str());
  for (const auto& m : r.missing) std::fprintf(stderr, "  missing: %s\n", m.c_str());
  if (!r.complete()) {
    std::fprintf(stderr, "rerun what failed or is missing: weaver experiment --resume %s\n",
                 dir.c_str());
  }
  if (c.kind == "experiment") {
    std::fprintf(stderr, "wrote %s/experiment.json and %s/report.html\n", dir.c_str(), dir.c_str());
  }
  if (c.kind == "faults") {
    std::fprintf(stderr, "wrote %s/faults.json, %s/faults.md and %s/report.html\n", dir.c_str(),
                 dir.c_str(), dir.c_str());
  }
  return r.complete() && !g_interrupted ? 0 : 1;
}

}  // namespace

int ExperimentCommand(const ExperimentOptions& o) {
  CheckCampaignOptions(o);
  if (!o.collect_dir.empty()) {
    return Collect(o.collect_dir, ReadManifest(o.collect_dir));
  }
  if (!o.resume_dir.empty()) {
    const fs::path dir(o.resume_dir);
    const Campaign c = ReadManifest(dir);
    const std::vector<std::size_t> todo =
        EntriesIn(dir, c, {EntryState::kFailed, EntryState::kMissing});
    std::fprintf(stderr, "resuming %s: %zu of %zu runs to do\n", dir.c_str(), todo.size(),
                 c.entries.size());
    if (!todo.empty() && !Execute(dir, c, todo, o)) return 0;
    return Collect(dir, c);
  }
  const Campaign c = !o.faults_path.empty()    ? FaultsCampaign(o)
                     : o.manifest_path.empty() ? ExperimentCampaign(o)
                                               : ManifestCampaign(o);
  const fs::path dir(o.out_dir);
  WriteManifest(dir, c);  // before anything runs: what was asked for is always on disk
  std::vector<std::size_t> all(c.entries.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  if (!Execute(dir, c, all, o)) return 0;
  if (g_interrupted) std::fprintf(stderr, "interrupted: aggregating the runs that finished\n");
  return Collect(dir, c);
}

int CalibrateCommand(const CalibrateOptions& o) {
  std::vector<adaptation::CalibrationTuple> tuples;
  try {
    tuples = adaptation::ReadCalibrationCsv(o.data_path);
  } catch (const std::exception& e) {
    throw ConfigError(o.data_path, {e.what()});
  }
  adaptation::AdaptationCoefficients fitted;
  try {
    fitted = adaptation::FitAdaptationCoefficients(tuples);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(o.data_path, {e.what()});
  }
  WriteText(o.out_path, adaptation::AdaptationSectionYaml(adaptation::AdaptationConfig{}, fitted));
  std::fprintf(stderr, "fitted (20)-(22) to %zu tuples; wrote %s\n", tuples.size(),
               o.out_path.c_str());
  return 0;
}

}  // namespace weaver::experiments
