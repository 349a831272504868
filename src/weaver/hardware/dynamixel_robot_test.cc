#include "weaver/hardware/dynamixel_robot.h"

#include <gtest/gtest.h>

#include <cmath>

#include "weaver/common/config.h"
#include "weaver/hardware/emulated_robot.h"

namespace weaver::hardware {
namespace {

// Short ramps so that the tests run in about a second each.
HardwareConfig FastConfig(int protocol) {
  HardwareConfig hw;
  hw.bus.protocol = protocol;
  hw.bus.firmware_mx64 = 41;
  hw.bus.firmware_mx106 = 41;
  hw.safety.ramp_time = 0.2;
  hw.safety.sit_time = 0.2;
  // A pty answers when the emulator thread gets the CPU: generous margins on a shared
  // machine (real-robot defaults: 4 ms reply latency, 0.1 s stale timeouts).
  hw.bus.reply_latency = 0.5;
  hw.safety.stale_timeout = 1.0;
  hw.safety.imu_timeout = 1.0;
  return hw;
}

RobotDevices DevicesOf(EmulatedRobot& emu) {
  RobotDevices d;
  d.bus = {emu.chain(0).device(), emu.chain(1).device()};
  d.imu = emu.imu()->device();
  return d;
}

stack::JointCommands Stand() {
  stack::JointCommands c;
  for (LegId leg : kAllLegs) {
    c.q_goal[static_cast<std::size_t>(JointIndex(leg, JointId::kFemur))] = 0.3;
    c.q_goal[static_cast<std::size_t>(JointIndex(leg, JointId::kTibia))] = 1.2;
  }
  return c;
}

int TorqueOn(EmulatedRobot& emu) {
  return emu.chain(0).num_torque_enabled() + emu.chain(1).num_torque_enabled();
}

class RobotTest : public ::testing::TestWithParam<int> {};

// The sitting pose is the IK of the footholds with the body lowered to safety.sit_height; a
// height the legs cannot reach is refused before anything is opened.
TEST(RobotConfigTest, AnUnreachableSittingHeightIsRefused) {
  HardwareConfig hw = FastConfig(2);
  RobotDevices none;
  EXPECT_NO_THROW(DynamixelRobot(none, hw, model::RobotConfig{}, false));
  hw.safety.sit_height = 0.45;
  try {
    DynamixelRobot robot(none, hw, model::RobotConfig{}, false);
    FAIL() << "sit_height 0.45 m accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("safety.sit_height"), std::string::npos) << e.what();
  }
}

TEST_P(RobotTest, StartsRampsRunsAndShutsDownWithEveryServoTorqueOff) {
  const HardwareConfig hw = FastConfig(GetParam());
  const model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, true);
  DynamixelRobot r(DevicesOf(emu), hw, robot, false);
  r.Start(Stand());
  EXPECT_EQ(TorqueOn(emu), kNumJoints);
  // After the ramp every goal is the standing pose (LM femur is ID 8).
  EXPECT_NEAR(emu.chain(0).goal(8), 0.3, 2e-3);
  stack::Measurements m;
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(r.WaitForTick(), stack::RobotStatus::kOk);
    r.Read(&m);
    r.Write(Stand());
  }
  EXPECT_GT(m.joints.count[0], 0u);
  EXPECT_GT(m.joints.count[1], 0u);
  EXPECT_GT(m.imu.count, 0u);
  // The emulated servo lags its goal (first order, 50 ms) and the last reading may be a cycle
  // old: 0.05 rad is far from any other pose the test could be in.
  EXPECT_NEAR(m.joints.q[static_cast<std::size_t>(JointIndex(LegId::kRightRear, JointId::kTibia))],
              1.2, 0.05);
  r.Stop();
  EXPECT_EQ(TorqueOn(emu), 0);
  EXPECT_TRUE(r.diagnostics().torque_off_confirmed);
  EXPECT_EQ(r.WaitForTick(), stack::RobotStatus::kStopped);
  r.Stop();  // idempotent
  EXPECT_EQ(r.Write(Stand()), stack::RobotStatus::kStopped);
}

TEST_P(RobotTest, RefusesToMoveOnAModelMismatch) {
  const HardwareConfig hw = FastConfig(GetParam());
  const model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, true);
  // The wiring expects MX-106 on every femur; tell it the robot has MX-64 there instead by
  // expecting a firmware no servo has.
  HardwareConfig wrong = hw;
  wrong.bus.firmware_mx106 = 42;
  DynamixelRobot r(DevicesOf(emu), wrong, robot, false);
  try {
    r.Start(Stand());
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("refusing to move, 12 servo check(s) failed"), std::string::npos) << what;
    EXPECT_NE(what.find("ID 2 (LF coxa_t): firmware 41, expected 42"), std::string::npos) << what;
  }
  EXPECT_EQ(TorqueOn(emu), 0);
}

TEST_P(RobotTest, WatchdogSitsDownOnAServoError) {
  const HardwareConfig hw = FastConfig(GetParam());
  const model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, true);
  DynamixelRobot r(DevicesOf(emu), hw, robot, false);
  r.Start(Stand());
  ServoFaultInjection overload;
  overload.error_bits =
      GetParam() == 1 ? std::uint8_t{dynamixel::kV1Overload} : std::uint8_t{dynamixel::kHwOverload};
  emu.chain(1).SetFaults(23, overload);  // RM femur
  stack::RobotStatus s = stack::RobotStatus::kOk;
  for (int k = 0; k < 1000 && s != stack::RobotStatus::kStopped; ++k) s = r.WaitForTick();
  ASSERT_EQ(s, stack::RobotStatus::kStopped);
  const RobotDiagnostics d = r.diagnostics();
  EXPECT_EQ(d.watchdog, WatchdogReason::kServoError);
  EXPECT_EQ(d.watchdog_detail, "ID 23 (RM femur): overload");
  EXPECT_EQ(TorqueOn(emu), 0);
}

TEST_P(RobotTest, WatchdogSitsDownOnImuLossAndOnStaleJoints) {
  const HardwareConfig hw = FastConfig(GetParam());
  const model::RobotConfig robot;
  {
    EmulatedRobot emu(hw, robot, true);
    DynamixelRobot r(DevicesOf(emu), hw, robot, false);
    r.Start(Stand());
    emu.imu()->SetSilent(true);
    stack::RobotStatus s = stack::RobotStatus::kOk;
    for (int k = 0; k < 1000 && s != stack::RobotStatus::kStopped; ++k) s = r.WaitForTick();
    EXPECT_EQ(s, stack::RobotStatus::kStopped);
    EXPECT_EQ(r.diagnostics().watchdog, WatchdogReason::kImuLoss);
    EXPECT_EQ(TorqueOn(emu), 0);
  }
  {
    EmulatedRobot emu(hw, robot, true);
    DynamixelRobot r(DevicesOf(emu), hw, robot, false);
    r.Start(Stand());
    ServoFaultInjection drop;
    drop.drop_replies = true;
    emu.chain(0).SetFaults(12, drop);
    stack::RobotStatus s = stack::RobotStatus::kOk;
    for (int k = 0; k < 1000 && s != stack::RobotStatus::kStopped; ++k) s = r.WaitForTick();
    EXPECT_EQ(s, stack::RobotStatus::kStopped);
    const RobotDiagnostics d = r.diagnostics();
    EXPECT_EQ(d.watchdog, WatchdogReason::kStaleJoints);
    EXPECT_NE(d.watchdog_detail.find("bus 0"), std::string::npos);
    // The silent servo still hears the torque-off sync write but cannot confirm it.
    EXPECT_EQ(TorqueOn(emu), 0);
    EXPECT_FALSE(d.torque_off_confirmed);
  }
}

TEST_P(RobotTest, ClampsGoalsToTheJointLimitsBelowTheController) {
  const HardwareConfig hw = FastConfig(GetParam());
  const model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, true);
  DynamixelRobot r(DevicesOf(emu), hw, robot, false);
  r.Start(Stand());
  stack::JointCommands c = Stand();
  c.q_goal[static_cast<std::size_t>(JointIndex(LegId::kLeftFront, JointId::kTibia))] = 3.0;
  ASSERT_EQ(r.WaitForTick(), stack::RobotStatus::kOk);
  r.Write(c);
  // The goal reaches the servo with the next bus cycle (whenever the loaded host runs it).
  for (int k = 0; k < 300 && std::abs(emu.chain(0).goal(4) - 1.2) < 1e-2; ++k) {
    r.WaitForTick();
  }
  EXPECT_NEAR(emu.chain(0).goal(4), robot.leg.tibia_limits.max, 2e-3);
  EXPECT_EQ(r.diagnostics().limit_clamps, 1u);
  r.Stop();
}

TEST_P(RobotTest, DryRunNeverEnablesTorque) {
  const HardwareConfig hw = FastConfig(GetParam());
  const model::RobotConfig robot;
  EmulatedRobot emu(hw, robot, true);
  DynamixelRobot r(DevicesOf(emu), hw, robot, true);
  r.Start(Stand());
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(r.WaitForTick(), stack::RobotStatus::kOk);
    r.Write(Stand());
  }
  EXPECT_EQ(TorqueOn(emu), 0);
  EXPECT_NEAR(emu.chain(0).goal(8), 0.0, 1e-9);
  r.Stop();
}

INSTANTIATE_TEST_SUITE_P(BothProtocols, RobotTest, ::testing::Values(1, 2),
                         [](const auto& param_info) {
                           return "Protocol" + std::to_string(param_info.param);
                         });

}  // namespace
}  // namespace weaver::hardware
