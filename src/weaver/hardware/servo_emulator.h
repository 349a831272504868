#pragma once
/// A byte-exact emulator of a Dynamixel servo chain on a pseudo-terminal: it answers the
/// real protocol 1.0 or 2.0 packets (ping, read, write, reboot, sync write, sync read, bulk
/// read) from a control table per servo, behind which a simple servo model runs, and it can
/// inject faults (lost replies, corrupt checksums/CRCs, hardware error bits). A client opens
/// device() like a serial port; nothing tells it from a real bus except the wire time.
///
/// Servo model (documented approximation, not MuJoCo): with torque on, the position follows
/// the goal as a first-order lag with time constant `time_constant_s`; the motor current is
/// i = (k_p (q_goal - q) + tau_ext) / k_t, with the servo stiffness k_p and the output torque
/// constant k_t of the servo type (model/robot_config.h); with torque off, i = 0 and q holds.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "weaver/dynamixel/control_table.h"
#include "weaver/dynamixel/protocol.h"
#include "weaver/dynamixel/serial_port.h"

namespace weaver::hardware {

/// One emulated servo.
struct EmulatedServo {
  std::uint8_t id = 1;
  const dynamixel::ModelInfo* model = nullptr;  ///< MX-64 or MX-106 on the chain's protocol
  std::uint8_t firmware = 41;                   ///< value of the firmware register
  double k_t = 1.62;                            ///< output torque constant [N m/A]
  double k_p = 150.0;                           ///< position stiffness [N m/rad]
  double q0 = 0.0;                              ///< initial position [rad]
};

/// What one emulated servo's output shaft is doing.
struct ServoPlantState {
  double q = 0.0;         ///< position [rad] in the servo's own frame (0 at count 2048)
  double velocity = 0.0;  ///< [rad/s]
  double current = 0.0;   ///< motor current [A]
  /// The plant's servo raised an Overload error (it dropped its torque): the emulator reports
  /// it in the error bits / Hardware Error Status and clears Torque Enable, as the firmware does.
  bool overload = false;
};

/// What the emulated servos drive: by default the built-in first-order model (see the file
/// comment); a simulator can stand behind the emulator instead by implementing this and
/// moving its joints to the goals it is given. Called on the emulator thread.
class ServoPlant {
 public:
  virtual ~ServoPlant() = default;
  /// The servo `id` has goal `q_goal` [rad] and torque `torque_on` at steady-clock time
  /// `t` [s]; returns the servo's state at `t`.
  virtual ServoPlantState Sample(std::uint8_t id, double q_goal, bool torque_on, double t) = 0;
  /// Position of servo `id` [rad, servo frame] before anything moved it (its first goal too).
  virtual double InitialPosition(std::uint8_t /*id*/) const { return 0.0; }
};

/// Faults to inject into one servo's replies.
struct ServoFaultInjection {
  bool drop_replies = false;      ///< never answer (a timeout on the master side)
  bool corrupt_checksum = false;  ///< answer with a wrong CRC (2.0) / checksum (1.0)
  /// 1.0: error bits set in every status packet (dynamixel::V1ErrorBit); 2.0: bits of the
  /// Hardware Error Status register (dynamixel::V2HardwareErrorBit), reported through the
  /// alert bit. Overload, overheating and input voltage turn the torque off, as the servos'
  /// default shutdown setting does.
  std::uint8_t error_bits = 0;
};

/// The emulator; runs its own thread from construction to destruction.
class ServoChainEmulator {
 public:
  /// What to emulate.
  struct Options {
    dynamixel::Protocol protocol = dynamixel::Protocol::kV2;
    std::vector<EmulatedServo> servos;
    double time_constant_s = 0.05;  ///< first-order position lag [s]
    double voltage = 12.0;          ///< reported input voltage [V]
    double temperature = 35.0;      ///< reported temperature [degC]
    /// The plant behind the servos; nullptr: the built-in first-order model.
    std::shared_ptr<ServoPlant> plant;
  };

  /// Creates the pty and starts the emulator thread; throws std::runtime_error for a servo
  /// without a model of the chain's protocol.
  explicit ServoChainEmulator(Options options);
  ~ServoChainEmulator();
  ServoChainEmulator(const ServoChainEmulator&) = delete;
  ServoChainEmulator& operator=(const ServoChainEmulator&) = delete;

  /// Path of the pseudo-terminal a client opens (e.g. /dev/pts/5).
  const std::string& device() const { return pty_.slave_path(); }
  /// Protocol the chain speaks.
  dynamixel::Protocol protocol() const { return options_.protocol; }

  /// Sets the faults of the servo with this ID (ignored for an unknown ID).
  void SetFaults(std::uint8_t id, const ServoFaultInjection& faults);
  /// External torque on a servo's output [N m] (load model input).
  void SetExternalTorque(std::uint8_t id, double tau);
  /// Present position of a servo [rad], or NaN for an unknown ID.
  double position(std::uint8_t id) const;
  /// Goal position of a servo [rad], or NaN for an unknown ID.
  double goal(std::uint8_t id) const;
  /// Whether a servo's torque is enabled (false for an unknown ID).
  bool torque_enabled(std::uint8_t id) const;
  /// Number of servos whose torque is enabled.
  int num_torque_enabled() const;
  /// Instruction packets handled so far.
  std::uint64_t packets_handled() const { return packets_.load(); }
  /// Instruction packets that failed to decode (bad CRC, length, ...).
  std::uint64_t packets_rejected() const { return rejected_.load(); }

 private:
  struct Servo;
  void Run();
  void Handle(const dynamixel::Packet& packet);
  Servo* Find(std::uint8_t id);
  const Servo* Find(std::uint8_t id) const;
  void Step(Servo& s, double now);
  // Sets a servo's injected faults; the shutdown errors clear Torque Enable. Lock held.
  void ApplyFaults(Servo& s, const ServoFaultInjection& faults);
  // Sends a status packet; `error_override` >= 0 replaces the error byte.
  void Reply(Servo& s, std::span<const std::uint8_t> params, int error_override = -1);
  void ReplyRead(Servo& s, std::uint16_t address, std::uint16_t length);
  void WriteTable(Servo& s, std::uint16_t address, std::span<const std::uint8_t> data);

  Options options_;
  dynamixel::PtyPair pty_;
  std::vector<Servo> servos_;
  mutable std::mutex mutex_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> packets_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::thread thread_;
};

}  // namespace weaver::hardware
