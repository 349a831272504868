#pragma once
/// One servo bus run at a fixed rate on its own thread (sec 3.1: two buses at 50 Hz). Each
/// cycle: one sync write of every servo's goal position, one sync read (2.0) or bulk read
/// (1.0) of position, current, voltage and temperature, then the readings are published.
/// Missing or corrupt replies leave a servo's values stale and are counted per servo.
/// Joint torque is tau = k_C i (sec 3.1), with k_C the servo type's torque constant, exactly
/// as the simulator computes it (sim/sensors.cc).

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "weaver/dynamixel/bus.h"
#include "weaver/dynamixel/control_table.h"
#include "weaver/stack/measurements.h"

namespace weaver::hardware {

/// One servo on a bus and the joint it drives.
struct BusServo {
  std::uint8_t id = 0;
  int joint_index = 0;  ///< JointIndex(leg, joint)
  const dynamixel::ModelInfo* model = nullptr;
  double direction = 1.0;    ///< servo sign relative to the joint
  double zero_offset = 0.0;  ///< joint angle at servo centre [rad]
  double k_C = 1.0;          ///< torque constant at the output [N m/A]
};

/// The latest reading of one servo.
struct ServoReading {
  double q = 0.0;                             ///< joint angle [rad]
  double current = 0.0;                       ///< joint-signed motor current [A]
  double tau = 0.0;                           ///< k_C * current [N m]
  double voltage = 0.0;                       ///< [V]
  double temperature = 0.0;                   ///< [degC]
  std::uint8_t flags = stack::kServoNoReply;  ///< stack::ServoFlag bits
  double stamp = stack::kNeverSampled;        ///< robot clock of the last good reply [s]
  std::uint64_t replies = 0;                  ///< good replies
  std::uint64_t missing = 0;                  ///< cycles without a reply (timeout)
  std::uint64_t corrupt = 0;                  ///< cycles with only a corrupt reply
  std::uint64_t stale_cycles = 0;             ///< cycles that ended with this servo's data stale
  std::uint64_t errors = 0;                   ///< replies with servo error bits set
};

/// Cycle timing of a bus, measured on the host.
struct BusTiming {
  std::uint64_t cycles = 0;
  double cycle_mean_s = 0.0;   ///< mean duration of the write + read exchange [s]
  double cycle_max_s = 0.0;    ///< [s]
  double jitter_rms_s = 0.0;   ///< RMS of cycle start minus its schedule [s]
  double jitter_max_s = 0.0;   ///< [s]
  std::uint64_t overruns = 0;  ///< cycles that took longer than the period
  double wire_time_s = 0.0;    ///< computed wire time of one cycle's packets at the baud [s]
};

/// A bus of servos. Setup calls (CheckServos, ReadPositions, SetTorque) run before Start();
/// while the thread runs, the other thread only calls SetGoals and Snapshot.
class ServoBus {
 public:
  /// A bus of `servos` (at least one, all of one protocol) cycled at `rate_hz`; stamps are
  /// steady-clock time minus `clock_origin_s`.
  ServoBus(std::unique_ptr<dynamixel::ByteStream> stream, dynamixel::Protocol protocol,
           std::vector<BusServo> servos, double rate_hz, dynamixel::BusOptions options,
           double clock_origin_s);
  ~ServoBus();
  ServoBus(const ServoBus&) = delete;
  ServoBus& operator=(const ServoBus&) = delete;

  /// Pings every servo and compares model and firmware (0: any) with the wiring. Returns one
  /// line per problem ("ID 7: no reply", "ID 3: model MX-64 (311), expected MX-106 ...").
  std::vector<std::string> CheckServos(int firmware_mx64, int firmware_mx106);
  /// Reads every servo's present position once into `q` (JointIndex order); false if any
  /// servo did not answer.
  bool ReadPositions(std::array<double, kNumJoints>* q);
  /// Writes torque enable to every servo (a sync write, sent twice) and reads it back from
  /// each; false if a servo did not confirm. At most 64 servos per bus. Never allocates.
  bool SetTorque(bool on);
  /// Starts the cycle thread. Goals must have been set first.
  void Start();
  /// Stops the cycle thread (idempotent).
  void StopThread();
  /// Whether the cycle thread runs.
  bool running() const { return running_; }

  /// Goals for the next cycle (JointIndex order; entries of other buses are ignored). Never
  /// allocates.
  void SetGoals(const std::array<double, kNumJoints>& q_goal);
  /// Torque enable per servo while the cycle runs (JointIndex order; entries of other buses are
  /// ignored). A servo switched off gets a Torque Enable 0 write in the next cycle, retried each
  /// cycle until it replies, then carries stack::kServoTorqueOff. Switching torque back on
  /// mid-run is not done (it needs a ramp from the present pose): only SetTorque does that.
  /// Never allocates.
  void SetTorqueEnable(const std::array<bool, kNumJoints>& enable);
  /// Sets the goals and sends them at once (setup ramps, before Start or after StopThread).
  void SendGoalsNow(const std::array<double, kNumJoints>& q_goal);
  /// Copies this bus's servos into `sample` (their joint entries), the bus stamp and count.
  void Snapshot(int bus_index, stack::JointSample* sample) const;
  /// Readings of this bus's servos, in the order given at construction.
  std::vector<ServoReading> readings() const;
  const std::vector<BusServo>& servos() const { return servos_; }
  BusTiming timing() const;
  dynamixel::BusStats stats() const;
  /// Whether the cycle sends goals (false: read only, for a dry run).
  void SetWriteGoals(bool write) { write_goals_ = write; }
  /// Runs one cycle on the calling thread (tests and benchmarks; not while running()).
  void CycleOnce();

 private:
  void Run();
  void Cycle(double now);

  std::unique_ptr<dynamixel::ByteStream> stream_;
  dynamixel::Bus bus_;
  std::vector<BusServo> servos_;
  double period_s_;
  double clock_origin_s_;
  // Cycle buffers, sized at construction (no allocation in the cycle).
  std::vector<std::uint8_t> ids_;
  std::vector<std::uint8_t> goal_bytes_;
  std::vector<std::uint8_t> read_bytes_;
  std::vector<dynamixel::Reply> replies_;
  std::vector<dynamixel::BulkReadEntry> bulk_;
  std::uint16_t read_address_ = 0;
  std::uint16_t read_length_ = 0;

  mutable std::mutex mutex_;
  std::vector<std::uint32_t> goal_raw_;          // guarded by mutex_
  std::vector<ServoReading> readings_;           // guarded by mutex_
  std::vector<std::uint8_t> torque_off_wanted_;  // guarded by mutex_
  std::vector<std::uint8_t> torque_off_done_;    // cycle thread only
  double bus_stamp_ = stack::kNeverSampled;
  std::uint64_t bus_count_ = 0;
  BusTiming timing_;
  double jitter_sq_sum_ = 0.0;
  double cycle_sum_ = 0.0;
  dynamixel::BusStats stats_copy_;

  std::atomic<bool> write_goals_{true};
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace weaver::hardware
