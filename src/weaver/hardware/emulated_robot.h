#pragma once
/// A whole emulated Weaver for tests, benchmarks and `weaver emulate`: one servo chain per bus
/// with the wiring's IDs and the models of Table 1 (MX-106 on coxa_t and femur, MX-64
/// elsewhere), and optionally the IMU, each on its own pseudo-terminal.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "weaver/hardware/hardware_config.h"
#include "weaver/hardware/imu_3dm_gx3.h"
#include "weaver/hardware/servo_emulator.h"
#include "weaver/model/robot_config.h"

namespace weaver::hardware {

/// The emulated servos of one bus as the wiring describes them. Firmware 0 in the config is
/// emulated as `default_firmware`; k_t and k_p come from the robot config's servo constants.
std::vector<EmulatedServo> EmulatedBusServos(const HardwareConfig& hardware,
                                             const model::RobotConfig& robot, int bus,
                                             std::uint8_t default_firmware = 41);

/// Two chains (or `num_servos` servos spread over `num_buses` chains) and an IMU.
class EmulatedRobot {
 public:
  /// The wiring's 30 servos on two buses (`with_imu`: and the IMU). With a `plant`, the servos
  /// drive it (a simulator behind the emulator) and start at its InitialPosition; without one,
  /// each servo runs the first-order model.
  EmulatedRobot(const HardwareConfig& hardware, const model::RobotConfig& robot, bool with_imu,
                std::shared_ptr<ServoPlant> plant = nullptr);
  /// `num_servos` servos with IDs 1..num_servos spread in order over `num_buses` buses, all of
  /// the models the wiring gives those IDs (MX-64 for IDs outside the wiring).
  EmulatedRobot(const HardwareConfig& hardware, const model::RobotConfig& robot, int num_servos,
                int num_buses, bool with_imu);

  /// Number of servo chains.
  int num_buses() const { return static_cast<int>(chains_.size()); }
  /// The chain of bus `bus`.
  ServoChainEmulator& chain(int bus) { return *chains_.at(static_cast<std::size_t>(bus)); }
  /// The IMU emulator, or nullptr.
  ImuEmulator* imu() { return imu_.get(); }
  /// The chain that holds servo `id`, or nullptr.
  ServoChainEmulator* ChainOf(std::uint8_t id);

 private:
  std::vector<std::unique_ptr<ServoChainEmulator>> chains_;
  std::vector<std::vector<std::uint8_t>> ids_;
  std::unique_ptr<ImuEmulator> imu_;
};

}  // namespace weaver::hardware
