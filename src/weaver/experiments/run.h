#pragma once
/// One closed-loop run of the simulated robot along a course (`weaver run`).

#include <csignal>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "weaver/experiments/run_summary.h"
#include "weaver/experiments/weaver_config.h"

namespace weaver::experiments {

struct Recording;  // viewer (issue 15)
class Timeseries;

/// What one `weaver run` does.
struct RunRequest {
  std::string scenario = "testbed";   ///< built-in name or path
  std::string mode = "non-adaptive";  ///< adaptation mode (sec 4.3.4)
  int seed = 1;                       ///< terrain and sensor-noise seed
  /// true: the scenario's own terrain (its `seed`) whatever the run seed, which then varies
  /// the sensor noise only; false: the run seed also draws the terrain (BuildTerrain).
  bool fixed_terrain = false;
  std::string out_dir;      ///< summary.json, timeseries.csv, config.yaml; "" writes nothing
  double max_time_s = 0.0;  ///< 0: from the course length
  bool progress = false;    ///< progress line on stderr
  std::string frames_dir;   ///< if set, the left camera image of every frame as PNG
  /// Viewer (issue 15): called after every control tick with the recording and the signals so
  /// far, and once more with done = true at the end (the live view of `weaver run --view`).
  std::function<void(const Recording&, const Timeseries&, bool done)> on_sample;
  /// When set and nonzero (a signal number, stored by a signal handler), the run ends after the
  /// current tick with outcome `interrupted` and writes what it has.
  const volatile std::sig_atomic_t* stop_signal = nullptr;
  /// Soak (issue 14 item 7): passes along the course, turning round at each end
  /// (navigation::LapWaypoints); 1 walks it once. The automatic time limit scales with it.
  int laps = 1;
  /// Soak: when set, one JSON line per health_period_s of robot time with the process memory
  /// and the tick times of that window (LoopHealthLog, scripts/soak).
  std::string health_log;
  double health_period_s = 60.0;  ///< [s] > 0
};

/// The terrain seed a run uses: none (the scenario's own) when the terrain is fixed, else the
/// run seed.
std::optional<std::uint32_t> RunTerrainSeed(const RunRequest& request);

/// Runs to the end of the course, a fall, a divergence or the time limit. Always returns a
/// summary (and writes the files when out_dir is set), whatever the outcome. Bad input
/// (unknown mode, bad scenario) throws ConfigError before anything runs.
RunSummary RunScenario(const WeaverConfig& config, const RunRequest& request);

}  // namespace weaver::experiments
