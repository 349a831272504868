#pragma once
/// The odometry's log of a run (`runner.vio_log`, vio/odometry_log.h) and `weaver vio-replay`,
/// which runs a log through the odometry again, with the run's configuration or a variant of
/// it, and judges both the replay and the run's own estimate against the recorded truth.

#include <memory>
#include <string>
#include <vector>

#include "weaver/experiments/weaver_config.h"

namespace weaver::stack {
class Controller;
}  // namespace weaver::stack

namespace weaver::vio {
class OdometryLogWriter;
}  // namespace weaver::vio

namespace weaver::experiments {

/// The run's odometry log: `out_dir`/vio_log when config.runner.vio_log is set (nullptr
/// otherwise), given to the controller. ConfigError when it is set for a run without the VIO
/// or without an output directory.
std::unique_ptr<vio::OdometryLogWriter> OpenVioLog(const WeaverConfig& config,
                                                   const std::string& out_dir,
                                                   stack::Controller* controller);

/// `weaver vio-replay` options.
struct VioReplayOptions {
  std::string log_dir;  ///< the run's vio_log directory
  /// YAML configuration; empty: the config.yaml beside the log (the run's), else defaults.
  std::string config_path;
  std::vector<std::string> overrides;  ///< `--set key.path=value` (the variant)
  std::string out_dir;  ///< frames.csv, features.csv and replay.json here ("": not written)
  bool json = false;    ///< print replay.json instead of the table
};

/// `weaver vio-replay`: replays the log; prints the drift of the replay and of the run's own
/// window against the truth, frame by frame at camera rate. Returns the exit code.
int VioReplayCommand(const VioReplayOptions& options);

}  // namespace weaver::experiments
