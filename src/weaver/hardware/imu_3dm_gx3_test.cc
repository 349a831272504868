#include "weaver/hardware/imu_3dm_gx3.h"

#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include "weaver/dynamixel/bus.h"

namespace weaver::hardware {
namespace {

TEST(Gx3Packet, RoundTripsAndValidatesTheChecksum) {
  Gx3C8 p;
  p.accel_g = {0.1f, -0.2f, -0.98f};
  p.rate_rad_s = {0.01f, 0.02f, -0.03f};
  p.M = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  p.timer = 0x01020304;
  std::array<std::uint8_t, kGx3C8Bytes> bytes{};
  EncodeGx3C8(p, bytes);
  EXPECT_EQ(bytes[0], 0xC8);
  // Timer big-endian at bytes 61-64; -0.98f big-endian at 9-12 (IEEE 754 0xBF7AE148).
  EXPECT_EQ(bytes[61], 0x01);
  EXPECT_EQ(bytes[64], 0x04);
  EXPECT_EQ(bytes[9], 0xBF);
  EXPECT_EQ(bytes[10], 0x7A);
  Gx3Decoder d;
  // Garbage first: skipped, counted.
  for (int g : {0x00, 0x13, 0x37}) EXPECT_FALSE(d.Feed(static_cast<std::uint8_t>(g)));
  bool got = false;
  for (std::uint8_t b : bytes) got = d.Feed(b);
  ASSERT_TRUE(got);
  EXPECT_EQ(d.skipped_bytes(), 3u);
  EXPECT_EQ(d.packet().timer, p.timer);
  EXPECT_FLOAT_EQ(d.packet().accel_g[2], -0.98f);
  // A wrong checksum is rejected and counted; the decoder resynchronizes on the next packet.
  bytes[66] ^= 0x01;
  for (std::uint8_t b : bytes) EXPECT_FALSE(d.Feed(b));
  EXPECT_EQ(d.checksum_errors(), 1u);
  bytes[66] ^= 0x01;
  for (std::uint8_t b : bytes) got = d.Feed(b);
  EXPECT_TRUE(got);
  EXPECT_EQ(d.packets(), 2u);
}

// Random packets with random corruption and garbage between them: every intact packet is
// decoded, nothing else is, and the decoder never stalls.
TEST(Gx3Packet, RandomStreamsDecodeEveryIntactPacket) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> stream;
    int intact = 0;
    for (int k = 0; k < 6; ++k) {
      Gx3C8 p;
      p.timer = static_cast<std::uint32_t>(rng());
      for (float& m : p.M) m = static_cast<float>(rng() % 1000) / 1000.0f;
      std::array<std::uint8_t, kGx3C8Bytes> bytes{};
      EncodeGx3C8(p, bytes);
      const auto what = rng() % 3;
      if (what == 1)
        bytes[1 + rng() % (kGx3C8Bytes - 1)] ^= static_cast<std::uint8_t>(1 + rng() % 255);
      if (what == 2) {
        for (int g = 0; g < 3; ++g) stream.push_back(static_cast<std::uint8_t>(rng() % 0xC8));
      }
      if (what != 1) ++intact;
      stream.insert(stream.end(), bytes.begin(), bytes.end());
    }
    Gx3Decoder d;
    int decoded = 0;
    for (std::uint8_t b : stream) decoded += d.Feed(b) ? 1 : 0;
    // A corrupted packet can hide the header of the next one only through a 0xC8 byte inside
    // it, so at most one intact packet per corrupt one may be lost, and none is invented.
    EXPECT_LE(decoded, intact) << "trial " << trial;
    EXPECT_GE(decoded, intact - (6 - intact)) << "trial " << trial;
  }
}

TEST(Gx3Frames, LevelAtRestAndAttitudeRoundTrip) {
  constexpr double kTol = 1e-6;  // float precision of the packet
  Gx3C8 level;
  level.accel_g = {0.0f, 0.0f, -1.0f};
  level.M = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const stack::ImuSample s = ToImuSample(level);
  EXPECT_NEAR(s.f_I.z(), kStandardGravity, kTol);
  EXPECT_NEAR(s.q_WI.angularDistance(Eigen::Quaterniond::Identity()), 0.0, kTol);
  // Roll 0.2, pitch -0.1, yaw 0.5 through the sensor's frames and back.
  stack::ImuSample in;
  in.q_WI = Eigen::AngleAxisd(0.5, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.1, Vec3::UnitY()) *
            Eigen::AngleAxisd(0.2, Vec3::UnitX());
  in.omega_I = Vec3(0.1, -0.2, 0.3);
  in.f_I = in.q_WI.conjugate() * Vec3(0, 0, kStandardGravity);
  const stack::ImuSample out = ToImuSample(FromImuSample(in, 0));
  EXPECT_NEAR(out.q_WI.angularDistance(in.q_WI), 0.0, kTol);
  EXPECT_NEAR((out.omega_I - in.omega_I).norm(), 0.0, kTol);
  EXPECT_NEAR((out.f_I - in.f_I).norm(), 0.0, 1e-5);
  // In the sensor's own axes (z down) the gravity reaction of a near-level sensor reads
  // about -1 g along z.
  const Gx3C8 raw = FromImuSample(in, 0);
  EXPECT_LT(raw.accel_g[2], -0.9f);
}

TEST(Gx3Driver, StreamsFromTheEmulatorWithStamps) {
  ImuEmulator emu(100.0);
  emu.SetAttitude(0.1, 0.0, 0.0);
  const double origin = dynamixel::SteadyNow();
  Imu3dmGx3 imu(emu.device(), kGx3DefaultBaud, origin);
  stack::ImuSample s;
  for (int i = 0; i < 100 && s.count < 5; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    imu.Latest(&s);
  }
  ASSERT_GE(s.count, 5u);
  EXPECT_TRUE(emu.streaming());
  const double roll = std::atan2(2 * (s.q_WI.w() * s.q_WI.x() + s.q_WI.y() * s.q_WI.z()),
                                 1 - 2 * (s.q_WI.x() * s.q_WI.x() + s.q_WI.y() * s.q_WI.y()));
  EXPECT_NEAR(roll, 0.1, 1e-5);
  EXPECT_GT(s.stamp, 0.0);
  EXPECT_LE(s.stamp, dynamixel::SteadyNow() - origin);
  // Stamps increase with the sensor timer and never lie after the packet's arrival; each
  // sample stands for the sensor-timer interval since the one before (100 Hz: about 10 ms).
  double last_stamp = s.stamp;
  for (int i = 0; i < 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(15));
    imu.Latest(&s);
    EXPECT_GE(s.stamp, last_stamp);
    EXPECT_LE(s.stamp, dynamixel::SteadyNow() - origin);
    EXPECT_GT(s.period, 0.0);
    EXPECT_LT(s.period, 0.1);
    last_stamp = s.stamp;
  }
  // A full sample (what a simulator behind the emulator sets) comes through in I.
  stack::ImuSample set;
  set.omega_I = Vec3(0.1, -0.2, 0.3);
  set.f_I = Vec3(0.5, 0.0, 9.0);
  emu.SetSample(set);
  const std::uint64_t before = s.count;
  for (int i = 0; i < 100 && s.count < before + 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    imu.Latest(&s);
  }
  EXPECT_NEAR((s.omega_I - set.omega_I).norm(), 0.0, 1e-6);
  EXPECT_NEAR((s.f_I - set.f_I).norm(), 0.0, 1e-5);
  // Corrupt checksums are counted and deliver nothing.
  emu.SetCorruptChecksum(true);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  imu.Latest(&s);
  const std::uint64_t count = s.count;
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  imu.Latest(&s);
  EXPECT_EQ(s.count, count);
  EXPECT_GT(imu.stats().checksum_errors, 0u);
}

}  // namespace
}  // namespace weaver::hardware
