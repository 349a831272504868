#pragma once
/// The hardware subcommands of `weaver` (DESIGN.md "Command line"):
///
///   weaver servo scan|ping|read|write|set-id|reboot --port P [--protocol 1|2] [--baud B]
///                [--id N] [--register NAME] [--value V] [--new-id N] [--json]
///   weaver emulate [--servos 30] [--buses 2] [--imu] [--protocol 1|2] [--seconds S]
///                  [--drop IDS] [--corrupt IDS] [--overload IDS] [--faults-after S]
///                  [--scenario S [--seed N] [--config F] [--set K=V] [--out DIR]]
///
/// Each returns the process exit code: 0 success, 1 runtime failure (a servo that does not
/// answer), 2 bad input (the message names the option and the value).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "weaver/hardware/servo_emulator.h"

namespace CLI {
class App;
}

namespace weaver::hardware {

/// Options of `weaver servo`.
struct ServoOptions {
  std::string action;  ///< scan, ping, read, write, set-id, reboot
  std::string port;
  int protocol = 2;
  int baud = 1000000;
  int id = -1;
  std::string reg;          ///< register name, e.g. goal_position (read, write)
  double value = 0.0;       ///< value in the register's unit (write)
  int new_id = -1;          ///< set-id
  int max_id = 252;         ///< scan: highest ID tried
  double timeout_ms = 4.0;  ///< reply latency allowed per request [ms]
  bool json = false;
};
/// Runs `weaver servo`; returns the exit code.
int ServoCommand(const ServoOptions& options);

/// Options of `weaver emulate`.
struct EmulateOptions {
  int servos = 30;
  int buses = 2;
  bool imu = false;
  int protocol = 2;
  std::string hardware_config;  ///< wiring and firmware of the emulated servos ("" = defaults)
  double seconds = 0.0;         ///< 0: until SIGINT/SIGTERM
  std::vector<int> drop;        ///< IDs that never answer
  std::vector<int> corrupt;     ///< IDs that answer with a wrong CRC/checksum
  std::vector<int> overload;    ///< IDs that report an overload error
  double faults_after_s = 0.0;  ///< inject the faults above this long after start-up [s]
  // A simulator behind the servos and the IMU (needs the wiring's 30 servos on 2 buses).
  std::string scenario;                ///< course the simulated robot stands on ("" = none)
  int seed = 0;                        ///< its terrain draw and sensor noise
  std::string config_path;             ///< weaver configuration of the simulator
  std::vector<std::string> overrides;  ///< `--set key.path=value`
  std::string out_dir;                 ///< where the plant writes its ground truth ("" = none)
};

class ImuEmulator;

/// What may stand behind `weaver emulate`'s servos and IMU instead of the first-order model
/// (apps/weaver puts the MuJoCo simulation there): the servos call Sample() on their threads.
class RobotPlant : public ServoPlant {
 public:
  /// Starts the plant; it feeds `imu` (may be nullptr) from then on.
  virtual void Start(ImuEmulator* imu) = 0;
  /// One line on what the plant models, for the device JSON.
  virtual std::string Describe() const = 0;
  /// Stops the plant and returns its ground truth as a JSON object; writes it to the options'
  /// out_dir when one was given.
  virtual std::string Finish() = 0;
};
/// Makes the plant for `weaver emulate --scenario`; throws ConfigError on bad input.
using RobotPlantFactory = std::function<std::shared_ptr<RobotPlant>(const EmulateOptions&)>;
/// Runs `weaver emulate` until a signal (or --seconds); returns the exit code. `make_plant`
/// builds the plant of --scenario (empty: --scenario is refused).
int EmulateCommand(const EmulateOptions& options, const RobotPlantFactory& make_plant = {});

/// `weaver hardware-config [--hardware F]`: prints the resolved hardware configuration
/// (wiring, buses, safety) as commented YAML that loads back (bad file: ConfigError, exit 2).
int HardwareConfigCommand(const std::string& hardware_config);

/// The hardware subcommands registered on the `weaver` app. Run() returns true and sets
/// `*exit_code` when one of them was selected.
class Commands {
 public:
  virtual ~Commands() = default;
  virtual bool Run(int* exit_code) = 0;
};
/// Adds `servo`, `emulate` and `hardware-config` to `app`; `make_plant` serves
/// `emulate --scenario`.
std::unique_ptr<Commands> RegisterCommands(CLI::App& app, RobotPlantFactory make_plant = {});

}  // namespace weaver::hardware
