#include "weaver/hardware/servo_bus.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace weaver::hardware {

using dynamixel::BusResult;
using dynamixel::FindRegister;
using dynamixel::Protocol;
using dynamixel::Reg;

namespace {

// Reads a little-endian register value of `size` bytes.
std::uint32_t GetLe(const std::uint8_t* p, int size) {
  std::uint32_t v = 0;
  for (int i = 0; i < size; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

// The readings block of a cycle: the smallest address range that holds present position,
// current, voltage and temperature (2.0: 126..146, 21 bytes; 1.0: 36..69, 34 bytes).
void ReadBlock(const dynamixel::ModelInfo& m, std::uint16_t* address, std::uint16_t* length) {
  int lo = 1 << 16;
  int hi = 0;
  for (Reg r : {Reg::kPresentPosition, Reg::kPresentCurrent, Reg::kPresentVoltage,
                Reg::kPresentTemperature}) {
    const dynamixel::RegisterInfo* info = FindRegister(m, r);
    lo = std::min(lo, static_cast<int>(info->address));
    hi = std::max(hi, info->address + info->size);
  }
  *address = static_cast<std::uint16_t>(lo);
  *length = static_cast<std::uint16_t>(hi - lo);
}

std::uint8_t FlagsOf(const dynamixel::ServoFault& f) {
  std::uint8_t flags = stack::kServoOk;
  if (f.overload || f.electrical_shock) flags |= stack::kServoOverload;
  if (f.overheating) flags |= stack::kServoOverheat;
  if (f.input_voltage) flags |= stack::kServoVoltage;
  return flags;
}

}  // namespace

ServoBus::ServoBus(std::unique_ptr<dynamixel::ByteStream> stream, Protocol protocol,
                   std::vector<BusServo> servos, double rate_hz, dynamixel::BusOptions options,
                   double clock_origin_s)
    : stream_(std::move(stream)),
      bus_(stream_.get(), protocol, options),
      servos_(std::move(servos)),
      period_s_(1.0 / rate_hz),
      clock_origin_s_(clock_origin_s) {
  const std::size_t n = servos_.size();
  const dynamixel::ModelInfo& m = *servos_.at(0).model;
  ReadBlock(m, &read_address_, &read_length_);
  const int goal_size = FindRegister(m, Reg::kGoalPosition)->size;
  for (const BusServo& s : servos_) ids_.push_back(s.id);
  goal_bytes_.assign(n * static_cast<std::size_t>(goal_size), 0);
  read_bytes_.assign(n * read_length_, 0);
  replies_.assign(n, {});
  for (const BusServo& s : servos_) bulk_.push_back({s.id, read_address_, read_length_});
  goal_raw_.assign(n, dynamixel::kCenterCount);
  readings_.assign(n, {});
  torque_off_wanted_.assign(n, 0);
  torque_off_done_.assign(n, 0);
  // Wire time of one cycle: the sync write, the read request and every reply.
  const bool v2 = protocol == Protocol::kV2;
  const std::size_t write_bytes = (v2 ? 14 : 8) + n * (1 + static_cast<std::size_t>(goal_size));
  const std::size_t request_bytes = v2 ? 14 + n : 7 + 3 * n;
  const std::size_t reply_bytes = n * ((v2 ? 11 : 6) + read_length_);
  timing_.wire_time_s =
      dynamixel::WireTime(write_bytes + request_bytes + reply_bytes, stream_->baud());
}

ServoBus::~ServoBus() { StopThread(); }

std::vector<std::string> ServoBus::CheckServos(int firmware_mx64, int firmware_mx106) {
  std::vector<std::string> problems;
  for (const BusServo& s : servos_) {
    dynamixel::PingInfo info;
    const dynamixel::Reply r = bus_.Ping(s.id, &info);
    const std::string who = "ID " + std::to_string(s.id) + " (" +
                            std::string(kLegNames[static_cast<std::size_t>(s.joint_index / 5)]) +
                            " " + kJointNames[static_cast<std::size_t>(s.joint_index % 5)] + ")";
    if (r.result != BusResult::kOk) {
      problems.push_back(who + ": " + std::string(dynamixel::BusResultName(r.result)));
      continue;
    }
    if (info.model_number != s.model->model_number) {
      const dynamixel::ModelInfo* found = dynamixel::FindModel(info.model_number);
      problems.push_back(who + ": model " + (found ? found->name : "unknown") + " (" +
                         std::to_string(info.model_number) + "), expected " + s.model->name + " (" +
                         std::to_string(s.model->model_number) + ")");
      continue;
    }
    const int want = std::string(s.model->name) == "MX-106" ? firmware_mx106 : firmware_mx64;
    if (want != 0 && info.firmware != want) {
      problems.push_back(who + ": firmware " + std::to_string(info.firmware) + ", expected " +
                         std::to_string(want));
    }
  }
  return problems;
}

bool ServoBus::ReadPositions(std::array<double, kNumJoints>* q) {
  bool all = true;
  for (const BusServo& s : servos_) {
    const dynamixel::RegisterInfo* pos = FindRegister(*s.model, Reg::kPresentPosition);
    std::array<std::uint8_t, 4> raw{};
    const dynamixel::Reply r = bus_.Read(s.id, pos->address, {raw.data(), pos->size});
    if (r.result != BusResult::kOk) {
      all = false;
      continue;
    }
    (*q)[static_cast<std::size_t>(s.joint_index)] =
        s.direction * dynamixel::RawToValue(*pos, GetLe(raw.data(), pos->size)) + s.zero_offset;
  }
  return all;
}

bool ServoBus::SetTorque(bool on) {
  const dynamixel::RegisterInfo* te = FindRegister(*servos_[0].model, Reg::kTorqueEnable);
  std::array<std::uint8_t, 64> buffer{};
  const std::size_t n = std::min(servos_.size(), buffer.size());
  std::fill_n(buffer.begin(), n, static_cast<std::uint8_t>(on ? 1 : 0));
  const std::span<const std::uint8_t> data{buffer.data(), n};
  // Sent twice: a sync write has no reply, so a lost packet would go unnoticed otherwise.
  bus_.SyncWrite(te->address, 1, ids_, data);
  bus_.SyncWrite(te->address, 1, ids_, data);
  bool all = true;
  for (const BusServo& s : servos_) {
    std::array<std::uint8_t, 1> v{};
    const dynamixel::Reply r = bus_.Read(s.id, te->address, v);
    if (r.result != BusResult::kOk) {
      // Unicast write as a fallback, then give up on this servo.
      const std::array<std::uint8_t, 1> want = {static_cast<std::uint8_t>(on ? 1 : 0)};
      if (bus_.Write(s.id, te->address, want).result != BusResult::kOk) all = false;
      continue;
    }
    if ((v[0] != 0) != on) all = false;
  }
  std::lock_guard lock(mutex_);
  for (ServoReading& r : readings_) {
    r.flags = static_cast<std::uint8_t>(on ? (r.flags & ~stack::kServoTorqueOff)
                                           : (r.flags | stack::kServoTorqueOff));
  }
  if (on) {
    std::fill(torque_off_wanted_.begin(), torque_off_wanted_.end(), 0);
    std::fill(torque_off_done_.begin(), torque_off_done_.end(), 0);
  }
  stats_copy_ = bus_.stats();
  return all;
}

void ServoBus::SetTorqueEnable(const std::array<bool, kNumJoints>& enable) {
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < servos_.size(); ++i) {
    if (!enable[static_cast<std::size_t>(servos_[i].joint_index)]) torque_off_wanted_[i] = 1;
  }
}

void ServoBus::SetGoals(const std::array<double, kNumJoints>& q_goal) {
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < servos_.size(); ++i) {
    const BusServo& s = servos_[i];
    const double q = q_goal[static_cast<std::size_t>(s.joint_index)];
    goal_raw_[i] = dynamixel::ValueToRaw(*FindRegister(*s.model, Reg::kGoalPosition),
                                         s.direction * (q - s.zero_offset));
  }
}

void ServoBus::SendGoalsNow(const std::array<double, kNumJoints>& q_goal) {
  SetGoals(q_goal);
  const dynamixel::RegisterInfo* goal = FindRegister(*servos_[0].model, Reg::kGoalPosition);
  {
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      for (int b = 0; b < goal->size; ++b) {
        goal_bytes_[i * goal->size + static_cast<std::size_t>(b)] =
            static_cast<std::uint8_t>(goal_raw_[i] >> (8 * b));
      }
    }
  }
  bus_.SyncWrite(goal->address, goal->size, ids_, goal_bytes_);
}

void ServoBus::Snapshot(int bus_index, stack::JointSample* sample) const {
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < servos_.size(); ++i) {
    const auto j = static_cast<std::size_t>(servos_[i].joint_index);
    const ServoReading& r = readings_[i];
    sample->q[j] = r.q;
    sample->current[j] = r.current;
    sample->tau[j] = r.tau;
    sample->flags[j] = r.flags;
  }
  sample->stamp[static_cast<std::size_t>(bus_index)] = bus_stamp_;
  sample->count[static_cast<std::size_t>(bus_index)] = bus_count_;
}

std::vector<ServoReading> ServoBus::readings() const {
  std::lock_guard lock(mutex_);
  return readings_;
}

BusTiming ServoBus::timing() const {
  std::lock_guard lock(mutex_);
  return timing_;
}

dynamixel::BusStats ServoBus::stats() const {
  std::lock_guard lock(mutex_);
  return stats_copy_;
}

void ServoBus::Start() {
  if (running_) return;
  stop_ = false;
  running_ = true;
  thread_ = std::thread([this] { Run(); });
}

void ServoBus::StopThread() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  running_ = false;
}

void ServoBus::CycleOnce() { Cycle(dynamixel::SteadyNow()); }

void ServoBus::Run() {
  double next = dynamixel::SteadyNow();
  while (!stop_) {
    const double start = dynamixel::SteadyNow();
    const double late = start - next;
    Cycle(start);
    const double end = dynamixel::SteadyNow();
    {
      std::lock_guard lock(mutex_);
      jitter_sq_sum_ += late * late;
      timing_.jitter_max_s = std::max(timing_.jitter_max_s, std::abs(late));
      timing_.jitter_rms_s = std::sqrt(jitter_sq_sum_ / static_cast<double>(timing_.cycles));
      if (end - start > period_s_) ++timing_.overruns;
    }
    next += period_s_;
    // After an overrun, restart the schedule instead of bursting to catch up.
    if (next < end) next = end;
    std::this_thread::sleep_until(std::chrono::steady_clock::time_point(
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(next))));
  }
}

void ServoBus::Cycle(double now) {
  const dynamixel::ModelInfo& m = *servos_[0].model;
  const dynamixel::RegisterInfo* goal = FindRegister(m, Reg::kGoalPosition);
  {
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      for (int b = 0; b < goal->size; ++b) {
        goal_bytes_[i * goal->size + static_cast<std::size_t>(b)] =
            static_cast<std::uint8_t>(goal_raw_[i] >> (8 * b));
      }
    }
  }
  if (write_goals_) bus_.SyncWrite(goal->address, goal->size, ids_, goal_bytes_);
  // Servos the controller switched off: one confirmed Torque Enable 0 write each.
  {
    std::array<std::uint8_t, 64> wanted{};
    {
      std::lock_guard lock(mutex_);
      std::copy_n(torque_off_wanted_.begin(), std::min(servos_.size(), wanted.size()),
                  wanted.begin());
    }
    const dynamixel::RegisterInfo* te = FindRegister(m, Reg::kTorqueEnable);
    const std::array<std::uint8_t, 1> off = {0};
    for (std::size_t i = 0; i < servos_.size() && i < wanted.size(); ++i) {
      if (!wanted[i] || torque_off_done_[i] || !write_goals_) continue;
      if (bus_.Write(servos_[i].id, te->address, off).result == BusResult::kOk) {
        torque_off_done_[i] = 1;
        std::lock_guard lock(mutex_);
        readings_[i].flags = static_cast<std::uint8_t>(readings_[i].flags | stack::kServoTorqueOff);
      }
    }
  }
  if (bus_.protocol() == Protocol::kV2) {
    bus_.SyncRead(read_address_, read_length_, ids_, read_bytes_, replies_);
  } else {
    bus_.BulkRead(bulk_, read_bytes_, replies_);
  }
  // 2.0 reports hardware errors only as the alert bit: read the register of those servos.
  std::array<std::uint8_t, 64> hw_error{};
  for (std::size_t i = 0; i < servos_.size() && i < hw_error.size(); ++i) {
    if (bus_.protocol() == Protocol::kV2 && replies_[i].result == BusResult::kOk &&
        (replies_[i].error & dynamixel::kV2AlertBit)) {
      std::array<std::uint8_t, 1> v{};
      const auto* reg = FindRegister(m, Reg::kHardwareErrorStatus);
      if (bus_.Read(servos_[i].id, reg->address, v).result == BusResult::kOk) hw_error[i] = v[0];
    }
  }
  const double end = dynamixel::SteadyNow();
  std::lock_guard lock(mutex_);
  for (std::size_t i = 0; i < servos_.size(); ++i) {
    const BusServo& s = servos_[i];
    ServoReading& r = readings_[i];
    const std::uint8_t torque_flag = r.flags & stack::kServoTorqueOff;
    if (replies_[i].result != BusResult::kOk) {
      if (replies_[i].result == BusResult::kTimeout) {
        ++r.missing;
      } else {
        ++r.corrupt;
      }
      ++r.stale_cycles;
      r.flags = static_cast<std::uint8_t>(r.flags | stack::kServoNoReply);
      continue;
    }
    const std::uint8_t* block = read_bytes_.data() + i * read_length_;
    auto value = [&](Reg reg) {
      const dynamixel::RegisterInfo* info = FindRegister(*s.model, reg);
      return dynamixel::RawToValue(*info,
                                   GetLe(block + (info->address - read_address_), info->size));
    };
    r.q = s.direction * value(Reg::kPresentPosition) + s.zero_offset;
    r.current = s.direction * value(Reg::kPresentCurrent);
    r.tau = s.k_C * r.current;
    r.voltage = value(Reg::kPresentVoltage);
    r.temperature = value(Reg::kPresentTemperature);
    dynamixel::ServoFault fault = dynamixel::DecodeStatusError(bus_.protocol(), replies_[i].error);
    if (bus_.protocol() == Protocol::kV2 && i < hw_error.size()) {
      const dynamixel::ServoFault hw = dynamixel::DecodeHardwareError(hw_error[i]);
      fault.overload |= hw.overload;
      fault.overheating |= hw.overheating;
      fault.input_voltage |= hw.input_voltage;
      fault.electrical_shock |= hw.electrical_shock;
    }
    r.flags = static_cast<std::uint8_t>(FlagsOf(fault) | torque_flag);
    if (fault.any()) ++r.errors;
    ++r.replies;
    r.stamp = end - clock_origin_s_;
  }
  // The bus is as fresh as its stalest servo.
  double oldest = end - clock_origin_s_;
  for (const ServoReading& r : readings_) oldest = std::min(oldest, r.stamp);
  bus_stamp_ = oldest;
  ++bus_count_;
  ++timing_.cycles;
  cycle_sum_ += end - now;
  timing_.cycle_mean_s = cycle_sum_ / static_cast<double>(timing_.cycles);
  timing_.cycle_max_s = std::max(timing_.cycle_max_s, end - now);
  stats_copy_ = bus_.stats();
}

}  // namespace weaver::hardware
