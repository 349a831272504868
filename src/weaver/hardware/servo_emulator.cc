#include "weaver/hardware/servo_emulator.h"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "weaver/dynamixel/bus.h"

namespace weaver::hardware {

using dynamixel::FindRegister;
using dynamixel::GetLe16;
using dynamixel::Instruction;
using dynamixel::Protocol;
using dynamixel::Reg;

struct ServoChainEmulator::Servo {
  EmulatedServo config;
  std::array<std::uint8_t, 256> table{};
  double q = 0.0;
  double q_goal = 0.0;
  double tau_ext = 0.0;
  double last_step = 0.0;
  ServoFaultInjection faults;

  std::uint32_t Get(Reg reg) const {
    const dynamixel::RegisterInfo* r = FindRegister(*config.model, reg);
    std::uint32_t v = 0;
    for (int i = 0; i < r->size; ++i)
      v |= static_cast<std::uint32_t>(table[r->address + i]) << (8 * i);
    return v;
  }
  void Set(Reg reg, std::uint32_t v) {
    const dynamixel::RegisterInfo* r = FindRegister(*config.model, reg);
    if (r == nullptr) return;
    for (int i = 0; i < r->size; ++i)
      table[r->address + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  void SetValue(Reg reg, double value) {
    const dynamixel::RegisterInfo* r = FindRegister(*config.model, reg);
    if (r != nullptr) Set(reg, dynamixel::ValueToRaw(*r, value));
  }
  double GetValue(Reg reg) const {
    return dynamixel::RawToValue(*FindRegister(*config.model, reg), Get(reg));
  }
  std::uint8_t id() const { return table[FindRegister(*config.model, Reg::kId)->address]; }
  bool torque_on() const { return Get(Reg::kTorqueEnable) != 0; }
};

ServoChainEmulator::ServoChainEmulator(Options options) : options_(std::move(options)) {
  const double now = dynamixel::SteadyNow();
  for (const EmulatedServo& c : options_.servos) {
    if (c.model == nullptr || c.model->protocol != options_.protocol) {
      throw std::runtime_error("servo emulator: servo " + std::to_string(c.id) +
                               " has no model of this protocol");
    }
    Servo s;
    s.config = c;
    s.q = c.q0;
    s.q_goal = c.q0;
    s.last_step = now;
    s.Set(Reg::kModelNumber, c.model->model_number);
    s.Set(Reg::kFirmwareVersion, c.firmware);
    s.Set(Reg::kId, c.id);
    // Factory settings: 1 Mbaud on both protocols, 0.5 ms return delay, reply to all.
    s.Set(Reg::kBaudRate, options_.protocol == Protocol::kV1 ? 1 : 3);
    s.Set(Reg::kReturnDelayTime, 250);
    s.Set(Reg::kStatusReturnLevel, 2);
    s.SetValue(Reg::kGoalPosition, c.q0);
    s.SetValue(Reg::kPresentPosition, c.q0);
    s.SetValue(Reg::kPresentVoltage, options_.voltage);
    s.SetValue(Reg::kPresentTemperature, options_.temperature);
    s.SetValue(Reg::kPresentCurrent, 0.0);
    servos_.push_back(s);
  }
  thread_ = std::thread([this] { Run(); });
}

ServoChainEmulator::~ServoChainEmulator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

ServoChainEmulator::Servo* ServoChainEmulator::Find(std::uint8_t id) {
  for (Servo& s : servos_) {
    if (s.id() == id) return &s;
  }
  return nullptr;
}

const ServoChainEmulator::Servo* ServoChainEmulator::Find(std::uint8_t id) const {
  for (const Servo& s : servos_) {
    if (s.id() == id) return &s;
  }
  return nullptr;
}

void ServoChainEmulator::SetFaults(std::uint8_t id, const ServoFaultInjection& faults) {
  std::lock_guard lock(mutex_);
  if (Servo* s = Find(id)) ApplyFaults(*s, faults);
}

void ServoChainEmulator::ApplyFaults(Servo& s, const ServoFaultInjection& faults) {
  s.faults = faults;
  if (options_.protocol == Protocol::kV2) s.Set(Reg::kHardwareErrorStatus, faults.error_bits);
  // Overload, overheating and input voltage are in the default shutdown mask.
  const std::uint8_t shutdown = options_.protocol == Protocol::kV1
                                    ? (dynamixel::kV1Overload | dynamixel::kV1Overheating)
                                    : (dynamixel::kHwOverload | dynamixel::kHwOverheating |
                                       dynamixel::kHwInputVoltage | dynamixel::kHwElectricalShock);
  if (faults.error_bits & shutdown) s.Set(Reg::kTorqueEnable, 0);
}

void ServoChainEmulator::SetExternalTorque(std::uint8_t id, double tau) {
  std::lock_guard lock(mutex_);
  if (Servo* s = Find(id)) s->tau_ext = tau;
}

double ServoChainEmulator::position(std::uint8_t id) const {
  std::lock_guard lock(mutex_);
  const Servo* s = Find(id);
  return s ? s->q : std::numeric_limits<double>::quiet_NaN();
}

double ServoChainEmulator::goal(std::uint8_t id) const {
  std::lock_guard lock(mutex_);
  const Servo* s = Find(id);
  return s ? s->GetValue(Reg::kGoalPosition) : std::numeric_limits<double>::quiet_NaN();
}

bool ServoChainEmulator::torque_enabled(std::uint8_t id) const {
  std::lock_guard lock(mutex_);
  const Servo* s = Find(id);
  return s != nullptr && s->torque_on();
}

int ServoChainEmulator::num_torque_enabled() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(
      std::count_if(servos_.begin(), servos_.end(), [](const Servo& s) { return s.torque_on(); }));
}

void ServoChainEmulator::Step(Servo& s, double now) {
  const double dt = std::max(now - s.last_step, 0.0);
  s.last_step = now;
  s.q_goal = s.GetValue(Reg::kGoalPosition);
  double current = 0.0;
  double velocity = 0.0;
  if (options_.plant) {
    const ServoPlantState st = options_.plant->Sample(s.id(), s.q_goal, s.torque_on(), now);
    s.q = st.q;
    velocity = st.velocity;
    current = st.current;
    if (st.overload && s.faults.error_bits == 0) {
      ServoFaultInjection tripped = s.faults;
      tripped.error_bits = options_.protocol == Protocol::kV1
                               ? std::uint8_t{dynamixel::kV1Overload}
                               : std::uint8_t{dynamixel::kHwOverload};
      ApplyFaults(s, tripped);
    }
  } else if (s.torque_on()) {
    const double q_before = s.q;
    s.q += (s.q_goal - s.q) * (1.0 - std::exp(-dt / options_.time_constant_s));
    velocity = dt > 0.0 ? (s.q - q_before) / dt : 0.0;
    current = (s.config.k_p * (s.q_goal - s.q) + s.tau_ext) / s.config.k_t;
  }
  s.SetValue(Reg::kPresentPosition, s.q);
  s.SetValue(Reg::kPresentVelocity, velocity);
  s.SetValue(Reg::kPresentCurrent, current);
  // 1.0 present load: a fraction of the stall torque, k_t * 4.1 A for the MX-64 class; the
  // emulator reports the current share of a nominal 6 N m (MX-64 stall torque at 12 V).
  s.SetValue(Reg::kPresentLoad, std::clamp(current * s.config.k_t / 6.0, -1.0, 1.0));
}

void ServoChainEmulator::Reply(Servo& s, std::span<const std::uint8_t> params, int error_override) {
  if (s.faults.drop_replies) return;
  std::uint8_t error = 0;
  if (error_override >= 0) {
    error = static_cast<std::uint8_t>(error_override);
  } else if (options_.protocol == Protocol::kV1) {
    error = s.faults.error_bits;
  } else if (s.Get(Reg::kHardwareErrorStatus) != 0) {
    error = dynamixel::kV2AlertBit;
  }
  std::array<std::uint8_t, dynamixel::kMaxPacketBytes> out{};
  const std::size_t n = dynamixel::EncodeStatus(options_.protocol, s.id(), error, params, out);
  if (n == 0) return;
  if (s.faults.corrupt_checksum) out[n - 1] ^= 0x5A;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(pty_.master_fd(), out.data() + done, n - done);
    if (w <= 0) {
      pollfd p{pty_.master_fd(), POLLOUT, 0};
      if (::poll(&p, 1, 50) <= 0) return;
      continue;
    }
    done += static_cast<std::size_t>(w);
  }
}

void ServoChainEmulator::ReplyRead(Servo& s, std::uint16_t address, std::uint16_t length) {
  if (address + length > s.table.size()) {
    // Outside the table: 1.0 range error, 2.0 access error, no data.
    Reply(s, {},
          options_.protocol == Protocol::kV1 ? static_cast<int>(dynamixel::kV1Range)
                                             : static_cast<int>(dynamixel::V2ErrorNumber::kAccess));
    return;
  }
  Step(s, dynamixel::SteadyNow());
  Reply(s, {s.table.data() + address, length});
}

void ServoChainEmulator::WriteTable(Servo& s, std::uint16_t address,
                                    std::span<const std::uint8_t> data) {
  if (address + data.size() > s.table.size()) return;
  Step(s, dynamixel::SteadyNow());
  // Torque cannot be enabled while a shutdown error is latched (reboot clears it).
  const auto* te = FindRegister(*s.config.model, Reg::kTorqueEnable);
  for (std::size_t i = 0; i < data.size(); ++i) {
    const std::size_t a = address + i;
    // Model number and firmware (addresses 0..2 on 1.0, 0..6 on 2.0) are read-only.
    const std::size_t first_writable = options_.protocol == Protocol::kV1 ? 3 : 7;
    if (a < first_writable) continue;
    if (a == te->address && data[i] != 0 && s.faults.error_bits != 0) continue;
    s.table[a] = data[i];
  }
}

void ServoChainEmulator::Handle(const dynamixel::Packet& p) {
  const bool v2 = options_.protocol == Protocol::kV2;
  const auto inst = static_cast<Instruction>(p.instruction);
  const std::span<const std::uint8_t> prm = p.param_span();
  const double now = dynamixel::SteadyNow();
  switch (inst) {
    case Instruction::kPing: {
      for (Servo& s : servos_) {
        if (p.id != dynamixel::kBroadcastId && s.id() != p.id) continue;
        if (v2) {
          std::array<std::uint8_t, 3> info{};
          dynamixel::PutLe16(info.data(), static_cast<std::uint16_t>(s.Get(Reg::kModelNumber)));
          info[2] = static_cast<std::uint8_t>(s.Get(Reg::kFirmwareVersion));
          Reply(s, info);
        } else {
          Reply(s, {});
        }
      }
      return;
    }
    case Instruction::kRead: {
      Servo* s = Find(p.id);
      if (s == nullptr) return;
      if (v2 && prm.size() == 4) ReplyRead(*s, GetLe16(prm.data()), GetLe16(prm.data() + 2));
      if (!v2 && prm.size() == 2) ReplyRead(*s, prm[0], prm[1]);
      return;
    }
    case Instruction::kWrite: {
      const std::size_t head = v2 ? 2 : 1;
      if (prm.size() < head) return;
      const std::uint16_t address = v2 ? GetLe16(prm.data()) : prm[0];
      for (Servo& s : servos_) {
        if (p.id != dynamixel::kBroadcastId && s.id() != p.id) continue;
        const std::uint8_t old_id = s.id();
        WriteTable(s, address, prm.subspan(head));
        if (p.id != dynamixel::kBroadcastId) {
          // The status packet comes from the ID the servo had when it got the packet.
          const std::uint8_t new_id = s.id();
          s.table[FindRegister(*s.config.model, Reg::kId)->address] = old_id;
          Reply(s, {});
          s.table[FindRegister(*s.config.model, Reg::kId)->address] = new_id;
          return;
        }
      }
      return;
    }
    case Instruction::kReboot: {
      Servo* s = Find(p.id);
      if (s == nullptr) return;
      s->faults.error_bits = 0;
      s->Set(Reg::kHardwareErrorStatus, 0);
      s->Set(Reg::kTorqueEnable, 0);
      Reply(*s, {});
      return;
    }
    case Instruction::kSyncWrite: {
      const std::size_t head = v2 ? 4 : 2;
      if (prm.size() < head) return;
      const std::uint16_t address = v2 ? GetLe16(prm.data()) : prm[0];
      const std::uint16_t length = v2 ? GetLe16(prm.data() + 2) : prm[1];
      for (std::size_t i = head; i + 1 + length <= prm.size(); i += 1u + length) {
        if (Servo* s = Find(prm[i])) WriteTable(*s, address, prm.subspan(i + 1, length));
      }
      return;
    }
    case Instruction::kSyncRead: {
      if (!v2 || prm.size() < 4) return;
      const std::uint16_t address = GetLe16(prm.data());
      const std::uint16_t length = GetLe16(prm.data() + 2);
      for (std::size_t i = 4; i < prm.size(); ++i) {
        if (Servo* s = Find(prm[i])) ReplyRead(*s, address, length);
      }
      return;
    }
    case Instruction::kBulkRead: {
      if (v2) {
        for (std::size_t i = 0; i + 5 <= prm.size(); i += 5) {
          if (Servo* s = Find(prm[i])) {
            ReplyRead(*s, GetLe16(prm.data() + i + 1), GetLe16(prm.data() + i + 3));
          }
        }
      } else {
        for (std::size_t i = 1; i + 3 <= prm.size(); i += 3) {
          if (Servo* s = Find(prm[i + 1])) ReplyRead(*s, prm[i + 2], prm[i]);
        }
      }
      return;
    }
    default:
      (void)now;
      return;
  }
}

void ServoChainEmulator::Run() {
  std::vector<std::uint8_t> buffer;
  buffer.reserve(4096);
  std::array<std::uint8_t, 1024> chunk{};
  while (!stop_) {
    pollfd p{pty_.master_fd(), POLLIN, 0};
    const int r = ::poll(&p, 1, 20);
    if (r <= 0) continue;
    const ssize_t n = ::read(pty_.master_fd(), chunk.data(), chunk.size());
    if (n <= 0) continue;
    buffer.insert(buffer.end(), chunk.begin(), chunk.begin() + n);
    for (;;) {
      dynamixel::Packet packet;
      std::size_t consumed = 0;
      std::size_t garbage = 0;
      const dynamixel::DecodeResult d =
          dynamixel::DecodePacket(options_.protocol, dynamixel::PacketKind::kInstruction, buffer,
                                  &packet, &consumed, &garbage);
      buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(consumed));
      if (d == dynamixel::DecodeResult::kOk) {
        ++packets_;
        std::lock_guard lock(mutex_);
        Handle(packet);
        continue;
      }
      if (d == dynamixel::DecodeResult::kNeedMore) break;
      ++rejected_;
    }
    // A half packet that never completes must not grow the buffer forever.
    if (buffer.size() > 4 * dynamixel::kMaxPacketBytes) buffer.clear();
  }
}

}  // namespace weaver::hardware
