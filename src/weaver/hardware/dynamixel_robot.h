#pragma once
/// The real Weaver behind the robot interface: two Dynamixel buses (legs 1-3 and 4-6), the
/// 3DM-GX3-25 IMU and optionally a stereo pair, with the safety a 10 kg robot needs:
///
///  - Start() pings every servo and compares ID, model and firmware with the wiring; any
///    mismatch refuses to move (std::runtime_error listing every problem). Then it reads the
///    present pose, enables torque and ramps linearly to the standing pose.
///  - Write() clamps every goal to the joint limits of the robot config (below the
///    controller; counted).
///  - The watchdog (checked every WaitForTick) trips on stale joint data, an IMU loss or a
///    servo error (overload, overheating, input voltage): the robot ramps to the sitting
///    pose, turns torque off, and WaitForTick returns kStopped from then on.
///  - Stop() does the same sit-down and torque-off; it is idempotent and never throws.
///  - Dry run: everything is read and checked, but torque stays off and no goal is sent.

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "weaver/hardware/hardware_config.h"
#include "weaver/hardware/imu_3dm_gx3.h"
#include "weaver/hardware/servo_bus.h"
#include "weaver/hardware/stereo_camera.h"
#include "weaver/model/robot_config.h"
#include "weaver/model/robot_model.h"
#include "weaver/stack/robot_interface.h"

namespace weaver::hardware {

/// Devices the backend opens.
struct RobotDevices {
  std::array<std::string, stack::kNumBuses> bus;  ///< serial devices of bus 0 and bus 1
  std::string imu;                                ///< IMU serial device ("" = none: refuses)
  std::string left_camera;   ///< OpenCV VideoCapture source of the left camera ("" = none)
  std::string right_camera;  ///< right camera
};

/// Why the watchdog tripped (kNone while it has not).
enum class WatchdogReason { kNone, kStaleJoints, kImuLoss, kServoError, kStopRequested };
/// Name of a WatchdogReason for logs and summary.json.
const char* WatchdogReasonName(WatchdogReason r);

/// What the backend counted.
struct RobotDiagnostics {
  WatchdogReason watchdog = WatchdogReason::kNone;
  std::string watchdog_detail;  ///< e.g. "ID 7 (LM femur): overload"
  std::uint64_t ticks = 0;
  std::uint64_t limit_clamps = 0;   ///< goals clamped to a joint limit
  std::uint64_t tick_overruns = 0;  ///< ticks that started after their deadline
  std::array<BusTiming, stack::kNumBuses> bus_timing{};
  std::array<dynamixel::BusStats, stack::kNumBuses> bus_stats{};
  ImuStats imu;
  bool torque_off_confirmed = false;  ///< every servo read back torque off after Stop
};

/// The hardware robot.
class DynamixelRobot : public stack::RobotInterface {
 public:
  /// Opens nothing yet: Start() opens the devices. `dry_run`: read and check only. Throws
  /// ConfigError when the sitting pose (safety.sit_height) is out of the legs' reach.
  DynamixelRobot(RobotDevices devices, HardwareConfig hardware, model::RobotConfig robot,
                 bool dry_run);
  ~DynamixelRobot() override;

  void Start(const stack::JointCommands& q_stand) override;
  stack::RobotStatus WaitForTick() override;
  stack::RobotStatus Read(stack::Measurements* m) override;
  bool ReadStereo(stack::StereoFrame* frame) override;
  stack::RobotStatus Write(const stack::JointCommands& commands) override;
  void Stop() override;
  double control_period() const override { return 1.0 / hardware_.control_rate; }

  /// Asks the robot to sit down and stop at the next tick (signal handlers may call this:
  /// it only stores to an atomic).
  void RequestStop() { stop_requested_ = true; }
  /// Counters so far (copies; allocates).
  RobotDiagnostics diagnostics() const;
  /// Robot clock now [s].
  double now() const;

 private:
  // Records why the watchdog tripped (no allocation: the text is built in diagnostics()) and
  // sits the robot down.
  void Trip(WatchdogReason reason, int bus, int joint, std::uint8_t flags, double age_s);
  void RampTo(const std::array<double, kNumJoints>& q_target, double duration_s);
  void SitDownAndTorqueOff();
  std::array<double, kNumJoints> PresentPose() const;

  RobotDevices devices_;
  HardwareConfig hardware_;
  model::RobotConfig robot_;
  bool dry_run_;
  double clock_origin_s_;
  std::array<std::unique_ptr<ServoBus>, stack::kNumBuses> buses_;
  std::unique_ptr<Imu3dmGx3> imu_;
  std::unique_ptr<StereoCamera> cameras_;
  std::array<model::JointLimit, kNumJoints> limits_{};
  std::array<double, kNumJoints> sit_pose_{};  // IK of the footholds at safety.sit_height

  bool started_ = false;
  bool stopped_ = false;
  std::atomic<bool> stop_requested_{false};
  double next_tick_s_ = 0.0;
  std::array<double, kNumJoints> last_goal_{};
  mutable RobotDiagnostics diag_;
  int trip_bus_ = -1;
  int trip_joint_ = -1;
  std::uint8_t trip_flags_ = 0;
  double trip_age_s_ = 0.0;
};

}  // namespace weaver::hardware
