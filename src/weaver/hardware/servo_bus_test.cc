#include "weaver/hardware/servo_bus.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "weaver/hardware/emulated_robot.h"
#include "weaver/model/robot_model.h"

namespace weaver::hardware {
namespace {

using dynamixel::Protocol;

// The 15 servos of bus 0 as the backend builds them (left legs, Table 1 models).
std::vector<BusServo> LeftBus(const HardwareConfig& hw, const model::RobotConfig& robot) {
  std::vector<BusServo> servos;
  const Protocol p = hw.bus.protocol == 1 ? Protocol::kV1 : Protocol::kV2;
  for (LegId leg : {LegId::kLeftFront, LegId::kLeftMiddle, LegId::kLeftRear}) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const bool mx106 = model::ServoTypeOf(static_cast<JointId>(j)) == model::ServoType::kMx106;
      BusServo s;
      s.id = static_cast<std::uint8_t>(hw.wiring[leg].ids[static_cast<std::size_t>(j)]);
      s.joint_index = JointIndex(leg, static_cast<JointId>(j));
      s.model = dynamixel::FindModel(mx106 ? "MX-106" : "MX-64", p);
      s.k_C = mx106 ? robot.mx106.k_C() : robot.mx64.k_C();
      servos.push_back(s);
    }
  }
  return servos;
}

// A pty reply is only as fast as the emulator thread gets scheduled on a loaded machine: the
// tests allow 50 ms (real servos: 0.5 ms return delay + adapter latency, BusOptions default).
dynamixel::BusOptions PtyOptions() {
  dynamixel::BusOptions o;
  o.reply_latency_s = 0.5;
  return o;
}

// The backend's bus 0 (LeftBus) on the emulator's first chain, cycled at 50 Hz.
std::unique_ptr<ServoBus> LeftBusOn(EmulatedRobot& emu, const HardwareConfig& hw,
                                    const model::RobotConfig& robot) {
  return std::make_unique<ServoBus>(dynamixel::OpenSerialPort(emu.chain(0).device(), hw.bus.baud),
                                    hw.bus.protocol == 1 ? Protocol::kV1 : Protocol::kV2,
                                    LeftBus(hw, robot), 50.0, PtyOptions(), dynamixel::SteadyNow());
}

class ServoBusTest : public ::testing::TestWithParam<int> {};

TEST_P(ServoBusTest, CycleReadsEveryServoAndComputesTorqueAsKcTimesCurrent) {
  HardwareConfig hw;
  hw.bus.protocol = GetParam();
  model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, false);
  const auto bus_ptr = LeftBusOn(emu, hw, robot);
  ServoBus& bus = *bus_ptr;
  EXPECT_TRUE(bus.CheckServos(0, 0).empty());
  ASSERT_TRUE(bus.SetTorque(true));
  std::array<double, kNumJoints> goal{};
  goal[static_cast<std::size_t>(JointIndex(LegId::kLeftMiddle, JointId::kFemur))] = 0.3;
  bus.SetGoals(goal);
  bus.CycleOnce();
  // Femur of LM is ID 8 (wiring 1..30), an MX-106: load it with 1 A worth of torque.
  emu.chain(0).SetExternalTorque(8, robot.mx106.k_C());
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  bus.CycleOnce();
  stack::JointSample sample;
  bus.Snapshot(0, &sample);
  const auto femur = static_cast<std::size_t>(JointIndex(LegId::kLeftMiddle, JointId::kFemur));
  EXPECT_NEAR(sample.q[femur], 0.3, 0.01);
  EXPECT_NEAR(sample.current[femur], 1.0, 0.05);
  EXPECT_DOUBLE_EQ(sample.tau[femur], robot.mx106.k_C() * sample.current[femur]);
  EXPECT_EQ(sample.flags[femur], stack::kServoOk);
  EXPECT_EQ(sample.count[0], 2u);
  EXPECT_GT(sample.stamp[0], 0.0);
  for (const ServoReading& r : bus.readings()) {
    EXPECT_EQ(r.replies, 2u);
    EXPECT_NEAR(r.voltage, 12.0, 1e-9);
    EXPECT_NEAR(r.temperature, 35.0, 1e-9);
  }
  // Bytes of one cycle at 10 bits per byte and 1 Mbaud. 2.0: sync write 14 + 15 * 5 = 89,
  // sync read 14 + 15 = 29, replies 15 * (11 + 21) = 480. 1.0: sync write 8 + 15 * 3 = 53,
  // bulk read 7 + 15 * 3 = 52, replies 15 * (6 + 34) = 600.
  const double bytes = GetParam() == 2 ? 89 + 29 + 480 : 53 + 52 + 600;
  EXPECT_NEAR(bus.timing().wire_time_s, bytes * 10.0 / 1e6, 1e-12);
}

TEST_P(ServoBusTest, MissingAndCorruptRepliesAreCountedPerServo) {
  HardwareConfig hw;
  hw.bus.protocol = GetParam();
  model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, false);
  const auto bus_ptr = LeftBusOn(emu, hw, robot);
  ServoBus& bus = *bus_ptr;
  ServoFaultInjection drop;
  drop.drop_replies = true;
  emu.chain(0).SetFaults(4, drop);
  ServoFaultInjection corrupt;
  corrupt.corrupt_checksum = true;
  emu.chain(0).SetFaults(11, corrupt);
  for (int k = 0; k < 3; ++k) bus.CycleOnce();
  const std::vector<ServoReading> r = bus.readings();
  for (std::size_t i = 0; i < r.size(); ++i) {
    const int id = bus.servos()[i].id;
    if (id == 4) {
      EXPECT_EQ(r[i].missing, 3u);
      EXPECT_TRUE(r[i].flags & stack::kServoNoReply);
    } else if (id == 11) {
      EXPECT_EQ(r[i].corrupt, 3u);
      EXPECT_EQ(r[i].replies, 0u);
    } else {
      EXPECT_EQ(r[i].replies, 3u) << "ID " << id;
      EXPECT_FALSE(r[i].flags & stack::kServoNoReply);
    }
  }
  // The bus is as stale as its stalest servo.
  stack::JointSample sample;
  bus.Snapshot(0, &sample);
  EXPECT_EQ(sample.stamp[0], stack::kNeverSampled);
  EXPECT_GE(bus.stats().crc_errors, 3u);
}

TEST_P(ServoBusTest, ServoErrorBitsBecomeFlags) {
  HardwareConfig hw;
  hw.bus.protocol = GetParam();
  model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, false);
  const auto bus_ptr = LeftBusOn(emu, hw, robot);
  ServoBus& bus = *bus_ptr;
  ServoFaultInjection hot;
  hot.error_bits = GetParam() == 1 ? std::uint8_t{dynamixel::kV1Overheating}
                                   : std::uint8_t{dynamixel::kHwOverheating};
  emu.chain(0).SetFaults(2, hot);
  bus.CycleOnce();
  stack::JointSample sample;
  bus.Snapshot(0, &sample);
  const auto i = static_cast<std::size_t>(JointIndex(LegId::kLeftFront, JointId::kCoxaT));
  EXPECT_TRUE(sample.flags[i] & stack::kServoOverheat);
  EXPECT_FALSE(sample.flags[i] & stack::kServoOverload);
}

// The controller switches one servo's torque off mid-run: the next cycle writes Torque Enable 0
// to it alone and flags it, the others keep their torque.
TEST_P(ServoBusTest, ATorqueOffCommandReachesThatServoOnly) {
  HardwareConfig hw;
  hw.bus.protocol = GetParam();
  model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, false);
  const auto bus_ptr = LeftBusOn(emu, hw, robot);
  ServoBus& bus = *bus_ptr;
  ASSERT_TRUE(bus.SetTorque(true));
  ASSERT_EQ(emu.chain(0).num_torque_enabled(), 15);
  std::array<bool, kNumJoints> enable{};
  enable.fill(true);
  const auto i = static_cast<std::size_t>(JointIndex(LegId::kLeftMiddle, JointId::kFemur));
  enable[i] = false;
  bus.SetTorqueEnable(enable);
  bus.CycleOnce();
  EXPECT_FALSE(emu.chain(0).torque_enabled(8));  // LM femur
  EXPECT_EQ(emu.chain(0).num_torque_enabled(), 14);
  bus.CycleOnce();  // written once, flagged from then on
  stack::JointSample sample;
  bus.Snapshot(0, &sample);
  EXPECT_TRUE(sample.flags[i] & stack::kServoTorqueOff);
  EXPECT_FALSE(sample.flags[i - 1] & stack::kServoTorqueOff);
  // Torque on again for the whole bus (a restart) clears the request.
  ASSERT_TRUE(bus.SetTorque(true));
  bus.CycleOnce();
  EXPECT_EQ(emu.chain(0).num_torque_enabled(), 15);
}

TEST_P(ServoBusTest, CheckServosNamesEveryMismatch) {
  HardwareConfig hw;
  hw.bus.protocol = GetParam();
  hw.bus.firmware_mx64 = 41;
  hw.bus.firmware_mx106 = 41;
  model::RobotConfig robot;
  // An emulated bus where ID 3 (LF femur, an MX-106 in the wiring) is an MX-64, ID 5 runs
  // another firmware and ID 9 is missing.
  const Protocol p = GetParam() == 1 ? Protocol::kV1 : Protocol::kV2;
  ServoChainEmulator::Options o;
  o.protocol = p;
  o.servos = EmulatedBusServos(hw, robot, 0);
  for (auto& s : o.servos) {
    if (s.id == 3) s.model = dynamixel::FindModel("MX-64", p);
    if (s.id == 5) s.firmware = 40;
  }
  o.servos.erase(std::remove_if(o.servos.begin(), o.servos.end(),
                                [](const EmulatedServo& s) { return s.id == 9; }),
                 o.servos.end());
  ServoChainEmulator emu(o);
  dynamixel::BusOptions options = PtyOptions();
  options.retries = 0;
  ServoBus bus(dynamixel::OpenSerialPort(emu.device(), hw.bus.baud), p, LeftBus(hw, robot), 50.0,
               options, dynamixel::SteadyNow());
  const std::vector<std::string> problems = bus.CheckServos(41, 41);
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_NE(problems[0].find("ID 3 (LF femur): model MX-64"), std::string::npos) << problems[0];
  EXPECT_NE(problems[1].find("ID 5 (LF tarsus): firmware 40, expected 41"), std::string::npos)
      << problems[1];
  EXPECT_NE(problems[2].find("ID 9 (LM tibia): timeout"), std::string::npos) << problems[2];
}

INSTANTIATE_TEST_SUITE_P(BothProtocols, ServoBusTest, ::testing::Values(1, 2),
                         [](const auto& param_info) {
                           return "Protocol" + std::to_string(param_info.param);
                         });

}  // namespace
}  // namespace weaver::hardware
