#include "weaver/hardware/imu_3dm_gx3.h"

#include <poll.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>

#include "weaver/dynamixel/bus.h"

namespace weaver::hardware {
namespace {

void PutBeFloat(std::uint8_t* p, float f) {
  const auto u = std::bit_cast<std::uint32_t>(f);
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(u >> (24 - 8 * i));
}
float GetBeFloat(const std::uint8_t* p) {
  std::uint32_t u = 0;
  for (int i = 0; i < 4; ++i) u = (u << 8) | p[i];
  return std::bit_cast<float>(u);
}
std::uint32_t GetBe32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | p[3];
}

// F = diag(1, -1, -1): sensor (x fwd, y right, z down) <-> I (x fwd, y left, z up), and
// NED <-> north-west-up.
const Mat3 kFlip = Vec3(1.0, -1.0, -1.0).asDiagonal();

}  // namespace

std::uint16_t Gx3Checksum(std::span<const std::uint8_t> bytes) {
  unsigned sum = 0;
  for (std::uint8_t b : bytes) sum += b;
  return static_cast<std::uint16_t>(sum & 0xFFFFu);
}

void EncodeGx3C8(const Gx3C8& pkt, std::span<std::uint8_t, kGx3C8Bytes> out) {
  out[0] = 0xC8;
  for (int i = 0; i < 3; ++i) PutBeFloat(&out[1 + 4 * i], pkt.accel_g[i]);
  for (int i = 0; i < 3; ++i) PutBeFloat(&out[13 + 4 * i], pkt.rate_rad_s[i]);
  for (int i = 0; i < 9; ++i) PutBeFloat(&out[25 + 4 * i], pkt.M[i]);
  for (int i = 0; i < 4; ++i) out[61 + i] = static_cast<std::uint8_t>(pkt.timer >> (24 - 8 * i));
  const std::uint16_t sum = Gx3Checksum(out.first(65));
  out[65] = static_cast<std::uint8_t>(sum >> 8);
  out[66] = static_cast<std::uint8_t>(sum & 0xFF);
}

bool Gx3Decoder::Feed(std::uint8_t byte) {
  if (size_ == 0 && byte != 0xC8) {
    ++skipped_bytes_;
    return false;
  }
  buffer_[size_++] = byte;
  if (size_ < kGx3C8Bytes) return false;
  size_ = 0;
  const std::uint16_t expect = static_cast<std::uint16_t>((buffer_[65] << 8) | buffer_[66]);
  if (Gx3Checksum({buffer_.data(), 65}) != expect) {
    ++checksum_errors_;
    // Resynchronize: the next 0xC8 inside the rejected bytes may start a real packet.
    for (std::size_t i = 1; i < kGx3C8Bytes; ++i) {
      if (buffer_[i] == 0xC8) {
        const std::size_t n = kGx3C8Bytes - i;
        std::memmove(buffer_.data(), buffer_.data() + i, n);
        size_ = n;
        skipped_bytes_ += i;
        return false;
      }
    }
    skipped_bytes_ += kGx3C8Bytes;
    return false;
  }
  for (int i = 0; i < 3; ++i) packet_.accel_g[i] = GetBeFloat(&buffer_[1 + 4 * i]);
  for (int i = 0; i < 3; ++i) packet_.rate_rad_s[i] = GetBeFloat(&buffer_[13 + 4 * i]);
  for (int i = 0; i < 9; ++i) packet_.M[i] = GetBeFloat(&buffer_[25 + 4 * i]);
  packet_.timer = GetBe32(&buffer_[61]);
  ++packets_;
  return true;
}

stack::ImuSample ToImuSample(const Gx3C8& p) {
  stack::ImuSample s;
  const Vec3 a(p.accel_g[0], p.accel_g[1], p.accel_g[2]);
  const Vec3 w(p.rate_rad_s[0], p.rate_rad_s[1], p.rate_rad_s[2]);
  Mat3 M;
  M << p.M[0], p.M[1], p.M[2], p.M[3], p.M[4], p.M[5], p.M[6], p.M[7], p.M[8];
  s.omega_I = kFlip * w;
  // The accelerometer measures specific force; at rest it reads -1 g along z_down.
  s.f_I = kStandardGravity * (kFlip * a);
  const Mat3 R_WI = kFlip * M.transpose() * kFlip;
  s.q_WI = Eigen::Quaterniond(R_WI).normalized();
  return s;
}

Gx3C8 FromImuSample(const stack::ImuSample& s, std::uint32_t timer) {
  Gx3C8 p;
  const Vec3 a = kFlip * s.f_I / kStandardGravity;
  const Vec3 w = kFlip * s.omega_I;
  const Mat3 M = (kFlip * s.q_WI.toRotationMatrix() * kFlip).transpose();
  for (int i = 0; i < 3; ++i) {
    p.accel_g[i] = static_cast<float>(a[i]);
    p.rate_rad_s[i] = static_cast<float>(w[i]);
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.M[3 * r + c] = static_cast<float>(M(r, c));
  }
  p.timer = timer;
  return p;
}

Imu3dmGx3::Imu3dmGx3(const std::string& device, int baud, double clock_origin_s)
    : port_(dynamixel::OpenSerialPort(device, baud)), clock_origin_s_(clock_origin_s) {
  // Stop whatever mode the sensor is in, then start continuous 0xC8.
  port_->Write(kGx3StopContinuous);
  port_->Flush();
  if (!port_->Write(kGx3StartContinuousC8)) {
    throw std::runtime_error("IMU '" + device + "': cannot send the continuous-mode command");
  }
  thread_ = std::thread([this] { Run(); });
}

Imu3dmGx3::~Imu3dmGx3() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (port_) port_->Write(kGx3StopContinuous);
}

void Imu3dmGx3::Latest(stack::ImuSample* sample) const {
  std::lock_guard lock(mutex_);
  *sample = latest_;
}

ImuStats Imu3dmGx3::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

void Imu3dmGx3::Run() {
  Gx3Decoder decoder;
  std::array<std::uint8_t, 512> chunk{};
  bool anchored = false;
  std::uint32_t last_timer = 0;
  double sensor_time = 0.0;  // seconds since the first packet, from the sensor timer
  double offset = 0.0;       // host time minus sensor time of the least-delayed packet [s]
  while (!stop_) {
    const long n = port_->Read(chunk, 0.05);
    if (n < 0) {
      std::lock_guard lock(mutex_);
      ++stats_.io_errors;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    for (long i = 0; i < n; ++i) {
      if (!decoder.Feed(chunk[static_cast<std::size_t>(i)])) continue;
      const double host = dynamixel::SteadyNow();
      const Gx3C8& p = decoder.packet();
      // The sample's rates and forces stand for the interval since the last packet (read as
      // the sensor's average over its output period, stack::ImuSample::period; the
      // configurable filter window is not modelled: an approximation). The first has none.
      double period = 0.0;
      if (anchored) {
        // Unsigned difference handles the 32-bit timer rollover (19 hours at 62.5 kHz).
        period = static_cast<double>(p.timer - last_timer) / kGx3TimerHz;
        sensor_time += period;
      }
      last_timer = p.timer;
      // Every packet arrives some delay after its sample: the smallest host-minus-sensor
      // difference seen is the best estimate of the clock offset, and it never puts a stamp
      // after its arrival. Otherwise the offset creeps up slowly (0.1 % of the difference per
      // packet) so that a sensor clock slower than the host's is followed without a jump.
      const double candidate = host - sensor_time;
      if (!anchored || candidate < offset) {
        offset = candidate;
      } else {
        offset += 1e-3 * (candidate - offset);
      }
      anchored = true;
      const double stamp = sensor_time + offset;
      stack::ImuSample s = ToImuSample(p);
      std::lock_guard lock(mutex_);
      s.count = latest_.count + 1;
      s.stamp = stamp - clock_origin_s_;
      s.period = period;
      latest_ = s;
      stats_.packets = decoder.packets();
      stats_.last_packet_host_s = host;
    }
    std::lock_guard lock(mutex_);
    stats_.checksum_errors = decoder.checksum_errors();
    stats_.skipped_bytes = decoder.skipped_bytes();
  }
}

ImuEmulator::ImuEmulator(double rate_hz) : rate_hz_(rate_hz) {
  // At rest, level: specific force straight up.
  state_.f_I = Vec3(0.0, 0.0, kStandardGravity);
  thread_ = std::thread([this] { Run(); });
}

ImuEmulator::~ImuEmulator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ImuEmulator::SetAttitude(double roll, double pitch, double yaw) {
  std::lock_guard lock(mutex_);
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Vec3::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                               Eigen::AngleAxisd(roll, Vec3::UnitX());
  state_.q_WI = q;
  // Specific force at rest: gravity reaction expressed in I.
  state_.f_I = q.conjugate() * Vec3(0.0, 0.0, kStandardGravity);
}

void ImuEmulator::SetSample(const stack::ImuSample& sample) {
  std::lock_guard lock(mutex_);
  state_ = sample;
}

void ImuEmulator::Run() {
  std::array<std::uint8_t, 64> cmd{};
  std::size_t cmd_size = 0;
  const double period = 1.0 / rate_hz_;
  double next = dynamixel::SteadyNow();
  const double t0 = next;
  std::array<std::uint8_t, kGx3C8Bytes> out{};
  while (!stop_) {
    pollfd p{pty_.master_fd(), POLLIN, 0};
    const double wait = streaming_ ? std::max(next - dynamixel::SteadyNow(), 0.0) : 0.02;
    if (::poll(&p, 1, static_cast<int>(wait * 1000.0)) > 0) {
      const ssize_t n = ::read(pty_.master_fd(), cmd.data() + cmd_size, cmd.size() - cmd_size);
      if (n > 0) cmd_size += static_cast<std::size_t>(n);
      // Look for the start and stop commands anywhere in what arrived; keep only a tail
      // that may be the beginning of a command.
      std::size_t used = 0;
      for (std::size_t i = 0; i + 3 <= cmd_size; ++i) {
        if (i + 4 <= cmd_size && std::memcmp(&cmd[i], kGx3StartContinuousC8.data(), 4) == 0) {
          // Reply: C4, C8, timer, checksum.
          std::array<std::uint8_t, 8> ack = {0xC4, 0xC8, 0, 0, 0, 0, 0, 0};
          const std::uint16_t sum = Gx3Checksum({ack.data(), 6});
          ack[6] = static_cast<std::uint8_t>(sum >> 8);
          ack[7] = static_cast<std::uint8_t>(sum & 0xFF);
          [[maybe_unused]] const ssize_t w = ::write(pty_.master_fd(), ack.data(), ack.size());
          streaming_ = true;
          next = dynamixel::SteadyNow();
          used = i + 4;
          i += 3;
        } else if (std::memcmp(&cmd[i], kGx3StopContinuous.data(), 3) == 0) {
          streaming_ = false;
          used = i + 3;
          i += 2;
        }
      }
      used = std::max(used, cmd_size > 3 ? cmd_size - 3 : std::size_t{0});
      std::memmove(cmd.data(), cmd.data() + used, cmd_size - used);
      cmd_size -= used;
    }
    const double now = dynamixel::SteadyNow();
    if (!streaming_ || now < next) continue;
    next += period;
    if (next < now) next = now + period;  // fell behind: do not burst
    if (silent_) continue;
    Gx3C8 pkt;
    {
      std::lock_guard lock(mutex_);
      pkt = FromImuSample(state_, static_cast<std::uint32_t>((now - t0) * kGx3TimerHz));
    }
    EncodeGx3C8(pkt, out);
    if (corrupt_) out[66] ^= 0x01;
    [[maybe_unused]] const ssize_t w = ::write(pty_.master_fd(), out.data(), out.size());
    ++sent_;
  }
}

}  // namespace weaver::hardware
