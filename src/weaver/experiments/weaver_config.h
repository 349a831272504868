#pragma once
/// The complete configuration of a Weaver run: the controller (StackConfig, flattened into
/// top-level sections), the simulator and the cameras. `weaver config` prints it;
/// config/weaver.yaml is this struct's defaults, printed.

#include "weaver/common/config.h"
#include "weaver/sim/camera_config.h"
#include "weaver/sim/sim_config.h"
#include "weaver/stack/stack_config.h"

namespace weaver::experiments {

/// Settings of the experiment runner itself.
struct RunnerConfig {
  double log_rate = 20.0;               ///< timeseries.csv rows per second [Hz]
  double min_speed_for_timeout = 0.04;  ///< time limit = length / this + margin [m/s]
  double timeout_margin = 30.0;         ///< [s]
  /// Render and process the stereo pair in every mode (the paper keeps vision running in all
  /// experiments, sec 5.4); false skips it in modes that do not use it (faster).
  bool perception_in_all_modes = true;
  /// Record the visual-inertial odometry's inputs and results in the run's vio_log directory
  /// (vio/odometry_log.h), for `weaver vio-replay`: about 0.1 MB per frame.
  bool vio_log = false;

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    v.Field("log_rate", log_rate, {"Hz", {1.0, 1000.0}, "timeseries.csv rows per second"});
    v.Field("min_speed_for_timeout", min_speed_for_timeout,
            {"m/s", {0.001, 1.0}, "time limit = course length / this + margin"});
    v.Field("timeout_margin", timeout_margin, {"s", {0.0, 1000.0}, "added to the time limit"});
    v.Field("perception_in_all_modes", perception_in_all_modes,
            {"-", {}, "run stereo perception also where adaptation ignores it"});
    v.Field("vio_log", vio_log,
            {"-", {}, "record the odometry's inputs in vio_log/ for weaver vio-replay"});
  }
};

/// The whole configuration of a run (config/weaver.yaml).
struct WeaverConfig {
  stack::StackConfig stack;  ///< the controller, flattened into top-level sections
  sim::SimConfig sim;        ///< the simulated robot
  sim::CameraConfig camera;  ///< the stereo pair (model/camera.h)
  RunnerConfig runner;       ///< the experiment runner

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    stack.VisitFields(v);
    v.Section("sim", sim, "MuJoCo simulation of the robot, sensors and power");
    v.Section("camera", camera, "stereo camera pair (sec 3.1)");
    v.Section("runner", runner, "experiment runner");
  }
};

/// Defaults, or the complete strict file at `path` (ConfigError on any problem).
WeaverConfig LoadWeaverConfig(const std::string& path);

/// As above, then applies command-line overrides "key.path=value" (`--set`) before the strict
/// load, so an override is validated exactly like the file (ConfigError naming key and value).
WeaverConfig LoadWeaverConfig(const std::string& path, const std::vector<std::string>& overrides);

/// `base` with the overrides "key.path=value" applied, validated like a file (ConfigError naming
/// key and value); for commands whose defaults differ from the built-in ones (`weaver bench`).
WeaverConfig ApplyWeaverOverrides(const WeaverConfig& base,
                                  const std::vector<std::string>& overrides);

/// The resolved configuration as commented YAML.
std::string WeaverConfigYaml(const WeaverConfig& config);

}  // namespace weaver::experiments
