#include "weaver/hardware/servo_emulator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "weaver/dynamixel/bus.h"

namespace weaver::hardware {
namespace {

using dynamixel::BusResult;
using dynamixel::Protocol;

ServoChainEmulator::Options TwoServos(Protocol p) {
  ServoChainEmulator::Options o;
  o.protocol = p;
  EmulatedServo a;
  a.id = 1;
  a.model = dynamixel::FindModel("MX-64", p);
  a.firmware = 41;
  EmulatedServo b = a;
  b.id = 2;
  b.model = dynamixel::FindModel("MX-106", p);
  b.k_t = 2.19;
  o.servos = {a, b};
  o.time_constant_s = 0.01;
  return o;
}

// Replies over a pty wait for the emulator thread to be scheduled: allow 0.5 s (load averages
// of 10 on two cores were seen while these tests ran).
dynamixel::BusOptions PtyOptions() {
  dynamixel::BusOptions o;
  o.reply_latency_s = 0.5;
  return o;
}

// Waits (up to 5 s) until the emulator has handled `n` packets.
void WaitHandled(const ServoChainEmulator& emu, std::uint64_t n) {
  for (int i = 0; i < 500 && emu.packets_handled() < n; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

class EmulatorTest : public ::testing::TestWithParam<Protocol> {};

// The real bus master against the emulator on a pty: ping, write, read, set-id, reboot.
TEST_P(EmulatorTest, AnswersTheRealProtocol) {
  const Protocol p = GetParam();
  ServoChainEmulator emu(TwoServos(p));
  auto port = dynamixel::OpenSerialPort(emu.device(), 1000000);
  dynamixel::Bus bus(port.get(), p, PtyOptions());
  dynamixel::PingInfo info;
  ASSERT_EQ(bus.Ping(2, &info).result, BusResult::kOk);
  EXPECT_EQ(info.model_number, p == Protocol::kV1 ? 320 : 321);
  EXPECT_EQ(info.firmware, 41);
  EXPECT_EQ(bus.Ping(9).result, BusResult::kTimeout);

  const dynamixel::ModelInfo& m = *dynamixel::FindModel("MX-64", p);
  const auto* te = dynamixel::FindRegister(m, dynamixel::Reg::kTorqueEnable);
  const auto* goal = dynamixel::FindRegister(m, dynamixel::Reg::kGoalPosition);
  const auto* pos = dynamixel::FindRegister(m, dynamixel::Reg::kPresentPosition);
  const std::array<std::uint8_t, 1> on = {1};
  ASSERT_EQ(bus.Write(1, te->address, on).result, BusResult::kOk);
  std::array<std::uint8_t, 4> g{};
  dynamixel::PutLe32(g.data(), 3072);  // +90 deg
  ASSERT_EQ(bus.Write(1, goal->address, std::span(g).first(goal->size)).result, BusResult::kOk);
  EXPECT_TRUE(emu.torque_enabled(1));
  EXPECT_NEAR(emu.goal(1), M_PI / 2, 1e-9);
  // First-order tracking: after 20 time constants the servo is at its goal.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  std::array<std::uint8_t, 4> raw{};
  ASSERT_EQ(bus.Read(1, pos->address, std::span(raw).first(pos->size)).result, BusResult::kOk);
  EXPECT_NEAR(dynamixel::RawToValue(*pos, dynamixel::GetLe32(raw.data())), M_PI / 2, 0.01);

  // set-id: write the ID register, the servo answers under its new ID.
  const auto* id = dynamixel::FindRegister(m, dynamixel::Reg::kId);
  const std::array<std::uint8_t, 1> new_id = {7};
  ASSERT_EQ(bus.Write(2, id->address, new_id).result, BusResult::kOk);
  EXPECT_EQ(bus.Ping(2).result, BusResult::kTimeout);
  EXPECT_EQ(bus.Ping(7).result, BusResult::kOk);
}

TEST_P(EmulatorTest, InjectsTimeoutsCorruptionAndErrorBits) {
  const Protocol p = GetParam();
  ServoChainEmulator emu(TwoServos(p));
  auto port = dynamixel::OpenSerialPort(emu.device(), 1000000);
  dynamixel::BusOptions options = PtyOptions();
  options.retries = 0;
  dynamixel::Bus bus(port.get(), p, options);
  ServoFaultInjection drop;
  drop.drop_replies = true;
  emu.SetFaults(1, drop);
  EXPECT_EQ(bus.Ping(1).result, BusResult::kTimeout);
  EXPECT_EQ(bus.stats().timeouts, 1u);
  // Change the fault only once the emulator has seen the request (it may run late).
  WaitHandled(emu, 1);
  ServoFaultInjection corrupt;
  corrupt.corrupt_checksum = true;
  emu.SetFaults(1, corrupt);
  EXPECT_EQ(bus.Ping(1).result, BusResult::kCorrupt);
  EXPECT_EQ(bus.stats().crc_errors, 1u);

  // Error bits: 1.0 reports them in every status packet; 2.0 sets the alert bit and the
  // Hardware Error Status register. Both turn the torque off.
  const dynamixel::ModelInfo& m = *dynamixel::FindModel("MX-64", p);
  const std::array<std::uint8_t, 1> on = {1};
  emu.SetFaults(1, {});
  ASSERT_EQ(
      bus.Write(1, dynamixel::FindRegister(m, dynamixel::Reg::kTorqueEnable)->address, on).result,
      BusResult::kOk);
  ServoFaultInjection overload;
  overload.error_bits = p == Protocol::kV1 ? std::uint8_t{dynamixel::kV1Overload}
                                           : std::uint8_t{dynamixel::kHwOverload};
  emu.SetFaults(1, overload);
  EXPECT_FALSE(emu.torque_enabled(1));
  const dynamixel::Reply r = bus.Ping(1);
  ASSERT_EQ(r.result, BusResult::kOk);
  if (p == Protocol::kV1) {
    EXPECT_TRUE(dynamixel::DecodeStatusError(p, r.error).overload);
  } else {
    EXPECT_TRUE(dynamixel::DecodeStatusError(p, r.error).alert);
    std::array<std::uint8_t, 1> hw{};
    ASSERT_EQ(bus.Read(1, 70, hw).result, BusResult::kOk);
    EXPECT_TRUE(dynamixel::DecodeHardwareError(hw[0]).overload);
  }
  // Reboot clears the latched error.
  ASSERT_EQ(bus.Reboot(1).result, BusResult::kOk);
  const dynamixel::Reply after = bus.Ping(1);
  ASSERT_EQ(after.result, BusResult::kOk);
  EXPECT_EQ(after.error, 0);
}

TEST_P(EmulatorTest, ReportsCurrentFromTheLoadModel) {
  const Protocol p = GetParam();
  ServoChainEmulator emu(TwoServos(p));
  auto port = dynamixel::OpenSerialPort(emu.device(), 1000000);
  dynamixel::Bus bus(port.get(), p, PtyOptions());
  const dynamixel::ModelInfo& m = *dynamixel::FindModel("MX-106", p);
  const std::array<std::uint8_t, 1> on = {1};
  ASSERT_EQ(
      bus.Write(2, dynamixel::FindRegister(m, dynamixel::Reg::kTorqueEnable)->address, on).result,
      BusResult::kOk);
  emu.SetExternalTorque(2, 2.19);  // 1 A at k_t = 2.19 N m/A, at rest on its goal
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto* cur = dynamixel::FindRegister(m, dynamixel::Reg::kPresentCurrent);
  std::array<std::uint8_t, 2> raw{};
  ASSERT_EQ(bus.Read(2, cur->address, raw).result, BusResult::kOk);
  // One count of the current register is 4.5 mA (1.0) or 3.36 mA (2.0).
  EXPECT_NEAR(dynamixel::RawToValue(*cur, dynamixel::GetLe16(raw.data())), 1.0, 0.005);
}

// A plant behind the emulator (what a simulator would implement) decides what the servos
// report; it sees the goals and torque states the bus sends.
TEST_P(EmulatorTest, APlantBehindTheEmulatorDrivesTheReadings) {
  struct FixedPlant : ServoPlant {
    double last_goal = 0.0;
    bool last_torque = false;
    ServoPlantState Sample(std::uint8_t, double q_goal, bool torque_on, double) override {
      last_goal = q_goal;
      last_torque = torque_on;
      return {0.7, 0.0, 1.5};
    }
  };
  const Protocol p = GetParam();
  ServoChainEmulator::Options o = TwoServos(p);
  auto plant = std::make_shared<FixedPlant>();
  o.plant = plant;
  ServoChainEmulator emu(o);
  auto port = dynamixel::OpenSerialPort(emu.device(), 1000000);
  dynamixel::Bus bus(port.get(), p, PtyOptions());
  const dynamixel::ModelInfo& m = *dynamixel::FindModel("MX-64", p);
  const std::array<std::uint8_t, 1> on = {1};
  ASSERT_EQ(
      bus.Write(1, dynamixel::FindRegister(m, dynamixel::Reg::kTorqueEnable)->address, on).result,
      BusResult::kOk);
  const auto* pos = dynamixel::FindRegister(m, dynamixel::Reg::kPresentPosition);
  const auto* cur = dynamixel::FindRegister(m, dynamixel::Reg::kPresentCurrent);
  std::array<std::uint8_t, 4> raw{};
  ASSERT_EQ(bus.Read(1, pos->address, std::span(raw).first(pos->size)).result, BusResult::kOk);
  EXPECT_NEAR(dynamixel::RawToValue(*pos, dynamixel::GetLe32(raw.data())), 0.7, 2 * M_PI / 4096);
  ASSERT_EQ(bus.Read(1, cur->address, std::span(raw).first(2)).result, BusResult::kOk);
  EXPECT_NEAR(dynamixel::RawToValue(*cur, dynamixel::GetLe16(raw.data())), 1.5, 0.005);
  EXPECT_TRUE(plant->last_torque);
}

// A plant whose servo trips its overload (the simulator's thermal model) makes the emulated
// servo report the Overload error and drop its torque, once per trip: a reboot clears it.
TEST_P(EmulatorTest, AnOverloadInThePlantIsReportedAndDropsTheTorque) {
  struct TrippingPlant : ServoPlant {
    std::atomic<bool> trip{false};
    ServoPlantState Sample(std::uint8_t, double q_goal, bool, double) override {
      ServoPlantState st;
      st.q = q_goal;
      st.overload = trip.exchange(false);
      return st;
    }
    double InitialPosition(std::uint8_t) const override { return 0.25; }
  };
  const Protocol p = GetParam();
  ServoChainEmulator::Options o = TwoServos(p);
  auto plant = std::make_shared<TrippingPlant>();
  o.plant = plant;
  o.servos[0].q0 = plant->InitialPosition(1);
  ServoChainEmulator emu(o);
  auto port = dynamixel::OpenSerialPort(emu.device(), 1000000);
  dynamixel::Bus bus(port.get(), p, PtyOptions());
  const dynamixel::ModelInfo& m = *dynamixel::FindModel("MX-64", p);
  const auto torque = dynamixel::FindRegister(m, dynamixel::Reg::kTorqueEnable)->address;
  const std::array<std::uint8_t, 1> on = {1};
  ASSERT_EQ(bus.Write(1, torque, on).result, BusResult::kOk);
  EXPECT_NEAR(emu.goal(1), 0.25, 2 * M_PI / 4096);  // the first goal is the plant's pose
  const auto* pos = dynamixel::FindRegister(m, dynamixel::Reg::kPresentPosition);
  std::array<std::uint8_t, 4> raw{};
  ASSERT_EQ(bus.Read(1, pos->address, std::span(raw).first(pos->size)).result, BusResult::kOk);
  EXPECT_EQ(bus.Ping(1).error, 0);
  plant->trip = true;
  ASSERT_EQ(bus.Read(1, pos->address, std::span(raw).first(pos->size)).result, BusResult::kOk);
  EXPECT_FALSE(emu.torque_enabled(1));
  const dynamixel::Reply r = bus.Ping(1);
  ASSERT_EQ(r.result, BusResult::kOk);
  EXPECT_TRUE(p == Protocol::kV1 ? dynamixel::DecodeStatusError(p, r.error).overload
                                 : dynamixel::DecodeStatusError(p, r.error).alert);
  ASSERT_EQ(bus.Reboot(1).result, BusResult::kOk);
  ASSERT_EQ(bus.Write(1, torque, on).result, BusResult::kOk);
  EXPECT_EQ(bus.Ping(1).error, 0);
  EXPECT_TRUE(emu.torque_enabled(1));
}

INSTANTIATE_TEST_SUITE_P(BothProtocols, EmulatorTest,
                         ::testing::Values(Protocol::kV1, Protocol::kV2),
                         [](const auto& param_info) {
                           return param_info.param == Protocol::kV1 ? std::string("Protocol1")
                                                                    : std::string("Protocol2");
                         });

}  // namespace
}  // namespace weaver::hardware
