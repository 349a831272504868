#pragma once
/// Configuration of the real robot's hardware: servo wiring (which ID on which bus for each
/// leg and joint), bus protocol and rates, joint calibration, the IMU link and the safety
/// behaviour. Loaded strictly like every config of the project (common/config.h).

#include <array>
#include <string>

#include "weaver/common/config.h"
#include "weaver/model/leg_id.h"

namespace weaver::hardware {

/// Servo IDs of one leg's joints. Weaver's IDs are not published; the shipped wiring numbers
/// the servos 1..30 in the project's joint order (leg-major LF, LM, LR, RR, RM, RF; joint-minor
/// coxa, coxa_t, femur, tibia, tarsus), legs 1-3 on bus 0 and legs 4-6 on bus 1 (sec 3.1).
struct LegWiringConfig {
  std::array<int, kJointsPerLeg> ids = {1, 2, 3, 4, 5};
  /// +1 when the servo's positive direction is the joint's positive direction, -1 otherwise.
  std::array<double, kJointsPerLeg> direction = {1, 1, 1, 1, 1};
  /// Joint angle at the servo's centre position 2048 [rad] (mounting offset).
  std::array<double, kJointsPerLeg> zero_offset = {0, 0, 0, 0, 0};

  template <class V>
  void VisitFields(V& v) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      v.Field((std::string("id_") + kJointNames[static_cast<std::size_t>(j)]).c_str(),
              ids[static_cast<std::size_t>(j)], {"-", {0, 252}, "servo ID on the leg's bus"});
    }
    v.Field("direction", direction, {"-", {-1.0, 1.0}, "servo direction per joint (+1 or -1)"});
    v.Field("zero_offset", zero_offset,
            {"rad", {-3.15, 3.15}, "joint angle at servo position 2048, per joint"});
  }
  void Check(ConfigProblems& problems) const {
    for (double d : direction) {
      if (d != 1.0 && d != -1.0) problems.Add("direction", "every entry must be +1 or -1");
    }
  }
};

/// The servo buses (two RS-485 buses, sec 3.1).
struct BusConfig {
  int protocol = 2;              ///< Dynamixel protocol of every servo: 1 or 2
  int baud = 1000000;            ///< [bit/s]; MX factory setting 57600, Weaver runs 1 Mbaud
  double rate = 50.0;            ///< bus cycles per second (sec 3.1: 50 Hz) [Hz]
  double reply_latency = 0.004;  ///< time a servo may take to start replying [s]
  int retries = 2;               ///< retries of single-servo requests (not of the cycle reads)
  /// Firmware version every MX-64 / MX-106 must report; 0 skips the check (a warning).
  /// Set these to what `weaver servo scan` reports on the robot.
  int firmware_mx64 = 0;
  int firmware_mx106 = 0;

  template <class V>
  void VisitFields(V& v) {
    v.Field("protocol", protocol, {"-", {1, 2}, "Dynamixel protocol version (1 or 2)"});
    v.Field("baud", baud, {"bit/s", {9600, 4500000}, "bus baud rate"});
    v.Field("rate", rate, {"Hz", {1.0, 200.0}, "bus cycle rate (sec 3.1: 50 Hz)"});
    v.Field("reply_latency", reply_latency,
            {"s", {0.0001, 1.0}, "servo reply latency allowed before a timeout"});
    v.Field("retries", retries, {"-", {0, 10}, "retries of single-servo requests"});
    v.Field("firmware_mx64", firmware_mx64,
            {"-", {0, 255}, "required MX-64 firmware version (0: not checked)"});
    v.Field("firmware_mx106", firmware_mx106,
            {"-", {0, 255}, "required MX-106 firmware version (0: not checked)"});
  }
};

/// The watchdog and the start/stop ramps.
struct SafetyConfig {
  double ramp_time = 3.0;           ///< torque-on ramp from the present pose to standing [s]
  double sit_time = 3.0;            ///< ramp from the present pose to the sitting pose [s]
  double stale_timeout = 0.1;       ///< joint data older than this trips the watchdog [s]
  double imu_timeout = 0.1;         ///< IMU data older than this trips the watchdog [s]
  bool stop_on_servo_error = true;  ///< overload / overheating / input voltage trip it
  /// Body origin above the foot tips when sitting [m]: half the body's thickness (robot
  /// body_size 0.04 m), so the belly rests on flat ground. The sitting pose is the IK of the
  /// nominal footholds at this height: the feet stay where they stand and the body comes
  /// straight down (checked in simulation behind the emulator: the torso ends on the ground).
  double sit_height = 0.02;
  template <class V>
  void VisitFields(V& v) {
    v.Field("ramp_time", ramp_time, {"s", {0.1, 30.0}, "torque-on ramp to the standing pose"});
    v.Field("sit_time", sit_time, {"s", {0.1, 30.0}, "ramp to the sitting pose"});
    v.Field("stale_timeout", stale_timeout,
            {"s", {0.02, 2.0}, "joint data older than this trips the watchdog"});
    v.Field("imu_timeout", imu_timeout,
            {"s", {0.01, 2.0}, "IMU data older than this trips the watchdog"});
    v.Field("stop_on_servo_error", stop_on_servo_error,
            {"-", {}, "servo overload/overheating/voltage errors trip the watchdog"});
    v.Field("sit_height", sit_height,
            {"m", {0.0, 0.5}, "body origin above the foot tips when sitting (belly down)"});
  }
};

/// Everything `weaver robot` and `weaver servo` need to know about the hardware.
struct HardwareConfig {
  double control_rate = 100.0;  ///< controller tick [Hz] (as sim.control_rate)
  int imu_baud = 115200;        ///< 3DM-GX3-25 factory baud rate [bit/s]
  BusConfig bus;
  SafetyConfig safety;
  PerLeg<LegWiringConfig> wiring = [] {
    PerLeg<LegWiringConfig> w;
    for (LegId leg : kAllLegs) {
      for (int j = 0; j < kJointsPerLeg; ++j) {
        w[leg].ids[static_cast<std::size_t>(j)] = Index(leg) * kJointsPerLeg + j + 1;
      }
    }
    return w;
  }();

  template <class V>
  void VisitFields(V& v) {
    v.Field("control_rate", control_rate, {"Hz", {1.0, 1000.0}, "controller tick"});
    v.Field("imu_baud", imu_baud, {"bit/s", {9600, 921600}, "IMU serial baud rate"});
    v.Section("bus", bus, "servo buses");
    v.Section("safety", safety, "watchdog and ramps");
    for (LegId leg : kAllLegs) {
      v.Section((std::string("wiring_") + kLegNames[Idx(leg)]).c_str(), wiring[leg],
                "servo IDs and calibration of one leg");
    }
  }
  void Check(ConfigProblems& problems) const;
};

/// Loads a hardware config file (strict); "" gives the defaults. Throws ConfigError.
HardwareConfig LoadHardwareConfig(const std::string& path);

}  // namespace weaver::hardware
