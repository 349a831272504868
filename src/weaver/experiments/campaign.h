#pragma once
/// A campaign: the list of runs behind `weaver experiment` (and the calibration sweep), written
/// as a manifest before anything runs, so that any backend can execute it, a crashed or
/// cancelled campaign can be resumed, and its results collected at any time.
///
/// On disk (DIR is the campaign's output directory):
///   DIR/manifest.json          the campaign (CampaignToJson), written once, atomically
///   DIR/runs/<id>/             one directory per entry: `weaver run --out` of that entry
///   DIR/runs/<id>/exit_code    the exit status of its `weaver run` (written by the backend
///                              when the process ends: a number, or "signal N")
/// An entry's state is read from these files alone (EntryStateOf), never from a backend's
/// memory, so local and Slurm campaigns are collected and resumed the same way.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace weaver::experiments {

/// Version of the manifest format; ReadManifest rejects other versions.
inline constexpr int kManifestVersion = 1;

/// One run of a campaign.
struct CampaignEntry {
  std::string id;        ///< stable and unique within the campaign: "<set>-seed<N>"
  std::string set;       ///< the set this run belongs to (an adaptation mode or a variant name)
  std::string scenario;  ///< built-in course name or absolute path of a scenario file
  std::string mode;      ///< adaptation mode of `weaver run --mode`
  int seed = 1;          ///< `weaver run --seed`
  bool fixed_terrain = false;  ///< `weaver run --fixed-terrain` (manifest key optional, false)
  std::string config_path;     ///< absolute path of a config file, or empty (defaults)
  std::vector<std::string> overrides;  ///< "key.path=value", passed as `weaver run --set`
  double max_time_s = 0.0;             ///< simulated time limit [s]; 0: automatic
};

/// A whole campaign: what to run and how to aggregate it.
struct Campaign {
  std::string kind = "experiment";  ///< "experiment" (aggregated into experiment.json) or "sweep"
  std::string scenario;             ///< display name of the course (experiment.json "scenario")
  std::string baseline;             ///< set the reductions are computed against (experiments)
  std::vector<std::string> sets;    ///< set names in report order
  int runs_per_set = 0;             ///< runs per set (experiment.json "runs")
  std::string config_path;          ///< config used for the report (absolute path or empty)
  std::vector<CampaignEntry> entries;
};

/// Where an entry stands, judged from its run directory.
enum class EntryState {
  kMissing,   ///< never ran, or is still running (no exit_code yet)
  kFinished,  ///< exit code 0 and a readable summary.json (the robot may still have fallen)
  kFailed,    ///< non-zero exit, crash, or no readable summary.json after the process ended
};

/// "missing", "finished" or "failed".
const char* EntryStateName(EntryState state);

/// Builds the campaign of an experiment: for each set (mode) runs seeds seed0 .. seed0+runs-1.
/// Entry ids are "<set>-seed<N>", the directories of the existing `runs/<set>-seed<N>` layout.
Campaign MakeExperimentCampaign(const std::string& scenario_arg, const std::string& scenario_name,
                                const std::vector<std::string>& modes, int runs, int seed0,
                                const std::string& baseline, const std::string& config_path,
                                double max_time_s);

/// Manifest JSON text of a campaign.
std::string CampaignToJson(const Campaign& campaign);

/// Parses a manifest; throws weaver::ConfigError naming `source`, the key and the value on
/// malformed input (wrong version, missing keys, duplicate ids, ids unsafe as a directory).
Campaign CampaignFromJson(const std::string& text, const std::string& source);

/// Writes DIR/manifest.json atomically (temporary file + rename). Throws std::runtime_error
/// naming the path when it cannot be written.
void WriteManifest(const std::filesystem::path& dir, const Campaign& campaign);

/// Reads DIR/manifest.json; throws weaver::ConfigError naming the file when it is missing or
/// malformed.
Campaign ReadManifest(const std::filesystem::path& dir);

/// Directory of an entry inside the campaign directory.
std::filesystem::path EntryDir(const std::filesystem::path& dir, const CampaignEntry& entry);

/// Command line of `weaver run` for an entry (without the program name).
std::vector<std::string> RunArguments(const std::filesystem::path& dir, const CampaignEntry& entry);

/// State of an entry from its run directory.
EntryState EntryStateOf(const std::filesystem::path& dir, const CampaignEntry& entry);

/// Why an entry failed, from its exit_code file (empty when it did not fail).
std::string EntryError(const std::filesystem::path& dir, const CampaignEntry& entry);

/// Indices of the entries in `states`.
std::vector<std::size_t> EntriesIn(const std::filesystem::path& dir, const Campaign& campaign,
                                   const std::vector<EntryState>& states);

/// Writes DIR/runs/<id>/exit_code for a process that ended with wait status `status`.
void WriteExitCode(const std::filesystem::path& dir, const CampaignEntry& entry, int wait_status);

/// Removes an entry's previous results (before it is run again by --resume).
void ClearEntry(const std::filesystem::path& dir, const CampaignEntry& entry);

/// Summary of a collected campaign.
struct CollectResult {
  std::size_t finished = 0;
  std::vector<std::string> failed;   ///< "id: reason"
  std::vector<std::string> missing;  ///< ids
  bool complete() const { return failed.empty() && missing.empty(); }
};

/// Aggregates whatever has finished into DIR/experiment.json and DIR/report.html (experiment
/// campaigns) and prints the tables on stdout. Failed and missing entries are listed in the
/// result and in experiment.json. `note` is added to the report's notes (e.g. interrupted).
CollectResult CollectCampaign(const std::filesystem::path& dir, const Campaign& campaign,
                              const std::string& note = "");

}  // namespace weaver::experiments
