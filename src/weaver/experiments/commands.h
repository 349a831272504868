#pragma once
/// The `weaver` subcommands (DESIGN.md "Command line"). Each returns the process exit code:
/// 0 success, 1 runtime failure. Bad input throws weaver::ConfigError (the caller maps it to
/// exit code 2 with the message naming file, key and value).

#include <functional>
#include <string>
#include <vector>

#include "weaver/experiments/campaign_backends.h"
#include "weaver/experiments/run.h"  // Recording, Timeseries forward declarations (issue 15)

namespace weaver::experiments {

/// `weaver config`: prints the resolved configuration (defaults, or the given file).
int ConfigCommand(const std::string& config_path);

/// `weaver run` options (DESIGN.md command line).
struct RunOptions {
  std::string scenario = "testbed";    ///< built-in course name or YAML path
  std::string mode = "non-adaptive";   ///< adaptation mode (sec 4.3.4)
  int seed = 1;                        ///< terrain and sensor-noise seed
  bool fixed_terrain = false;          ///< the scenario's own terrain; the seed varies noise only
  std::string config_path;             ///< empty: built-in defaults (= config/weaver.yaml)
  std::string out_dir = "out/run";     ///< summary.json, timeseries.csv, config.yaml
  double max_time_s = 0.0;             ///< 0: derived from the course length
  bool progress = true;                ///< progress on stderr
  std::string frames_dir;              ///< save the left camera image of every frame here (PNG)
  int laps = 1;                        ///< passes along the course, turning at each end (soak)
  std::string health_log;              ///< per-minute memory and tick times, JSON lines (soak)
  std::vector<std::string> overrides;  ///< `--set key.path=value`, applied to the config
  /// Viewer (issue 15): see RunRequest::on_sample.
  std::function<void(const Recording&, const Timeseries&, bool done)> on_sample;
};
/// `weaver run`: one closed-loop run; returns the exit code.
int RunCommand(const RunOptions& options);

/// `weaver experiment` options.
struct ExperimentOptions {
  std::string scenario = "testbed";  ///< built-in course name or YAML path
  /// "all" or a comma-separated list; empty: all modes, or none when variants are given
  std::string modes;
  /// `--variant NAME:key=value[,key=value...]`: a set of runs with these config overrides (on
  /// top of --set); the key `mode` picks its adaptation mode (default: the first of --modes,
  /// or non-adaptive)
  std::vector<std::string> variants;
  int runs = 3;                ///< runs (seeds) per set
  std::string baseline;        ///< empty: non-adaptive (testbed) / exteroceptive (grass)
  int jobs = 1;                ///< parallel runs (local backend)
  int seed = 1;                ///< first seed; run i uses seed + i
  bool fixed_terrain = false;  ///< every run on the scenario's own terrain draw
  std::string config_path;     ///< YAML configuration ("" = defaults)
  std::string out_dir = "out/experiment";  ///< manifest.json, experiment.json, report.html, runs/
  double max_time_s = 0.0;                 ///< per-run time limit; 0 from the course length [s]
  std::vector<std::string> overrides;      ///< `--set key.path=value` for every run
  std::string backend = "local";           ///< "local" (process pool) or "slurm" (job array)
  SlurmOptions slurm;                      ///< job settings for --backend slurm
  std::string manifest_path;  ///< run this manifest (e.g. a calibration sweep) instead of modes
  /// `--faults FILE`: a fault campaign (sim/fault_campaign.h): every case x --runs seeds, on
  /// the file's course and mode; faults.json, faults.md and report.html
  std::string faults_path;
  std::string collect_dir;  ///< `--collect DIR`: aggregate what has finished, run nothing
  std::string resume_dir;   ///< `--resume DIR`: run only the failed and missing entries
};
/// `weaver experiment`: builds the campaign (modes x seeds, or a given manifest), writes
/// DIR/manifest.json, runs it on the chosen backend and aggregates; or collects / resumes an
/// existing campaign directory. Returns 0 when every run has results, 1 otherwise (or when a
/// Slurm campaign was only submitted: collect it later).
int ExperimentCommand(const ExperimentOptions& options);
/// Prints an experiment.json's tables (sets, and per segment against the baseline) on stdout.
void PrintExperimentTables(const std::string& experiment_json,
                           const std::vector<std::string>& segments);

/// `weaver terrain` options.
struct TerrainOptions {
  std::string scenario = "testbed";     ///< built-in course name or YAML path
  std::string config_path;              ///< YAML configuration ("" = defaults)
  std::string out_dir = "out/terrain";  ///< terrain.json
};
/// `weaver terrain`: exteroceptive perception along a course; returns the exit code.
int TerrainCommand(const TerrainOptions& options);

/// `weaver calibrate` options.
struct CalibrateOptions {
  std::string data_path;  ///< calibration CSV
  std::string out_path;   ///< fitted adaptation YAML
};
/// `weaver calibrate`: fits (20)-(22); returns the exit code.
int CalibrateCommand(const CalibrateOptions& options);

/// `weaver bench` options.
struct BenchOptions {
  bool json = false;     ///< print JSON instead of a table
  double seconds = 1.0;  ///< measuring time per figure [s]
  /// Config overrides "key.path=value" applied to the defaults (strict, like `run --set`).
  std::vector<std::string> overrides;
};
/// `weaver bench`: performance figures; returns the exit code.
int BenchCommand(const BenchOptions& options);

}  // namespace weaver::experiments
