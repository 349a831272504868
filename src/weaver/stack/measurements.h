#pragma once
/// The data that crosses the robot interface (the hardware abstraction of Figure 4's outer
/// box): what the controller reads from a robot each control tick, and what it writes back.
/// Plain structs of fixed size, no heap, so that a simulator, a Dynamixel backend or a log
/// replay can fill them inside the control tick.
///
/// Every sensor group carries the time of its last sample (`stamp`, robot clock [s]) and an
/// update counter, so the controller can tell fresh from stale data without knowing the
/// sensor rates. A group that was never updated has stamp = kNeverSampled and count = 0.

#include <array>
#include <cstdint>
#include <limits>

#include "weaver/common/types.h"
#include "weaver/model/leg_id.h"

namespace weaver::stack {

/// Stamp of a sensor group that has not delivered a sample yet [s].
inline constexpr double kNeverSampled = -std::numeric_limits<double>::infinity();

/// Number of servo buses (sec 3.1: two buses, legs 1-3 on bus 0 and legs 4-6 on bus 1).
inline constexpr int kNumBuses = 2;

/// Servo bus of a leg: 0 for the left legs 1-3, 1 for the right legs 4-6.
constexpr int BusOf(LegId leg) { return PaperNumber(leg) <= 3 ? 0 : 1; }

/// IMU sample in the IMU frame I, whose axes are those of B (Microstrain 3DM-GX3-25, 100 Hz).
struct ImuSample {
  Vec3 omega_I = Vec3::Zero();  ///< angular rate of I in W, expressed in I [rad/s] (raw gyro)
  Vec3 f_I = Vec3::Zero();      ///< specific force (acceleration minus gravity) in I [m/s^2]
  /// The sensor's on-board attitude estimate of I in W (roll and pitch gravity-referenced;
  /// yaw may drift). R_WI = Rz(yaw) Ry(pitch) Rx(roll).
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();
  double stamp = kNeverSampled;  ///< [s]
  /// omega_I and f_I are averages over the output period that ends at the stamp,
  /// (stamp - period, stamp] [s] (the 3DM-GX3-25 averages its internal samples over the output
  /// period, and its delta-angle and delta-velocity outputs integrate over it); 0: an
  /// instantaneous sample.
  double period = 0.0;
  std::uint64_t count = 0;  ///< samples delivered so far
};

/// Per-servo status flags a bus reports alongside its readings (Dynamixel hardware error
/// register and reply bookkeeping), as a bit set.
enum ServoFlag : std::uint8_t {
  kServoOk = 0,
  kServoOverload = 1u << 0,   ///< overload error: the servo dropped its torque
  kServoOverheat = 1u << 1,   ///< overheating error
  kServoVoltage = 1u << 2,    ///< input voltage out of range
  kServoNoReply = 1u << 3,    ///< no (or a corrupt) reply in the last cycle: values are stale
  kServoTorqueOff = 1u << 4,  ///< torque is disabled
};

/// Joint bus readings in JointIndex order (leg-major, joint-minor).
struct JointSample {
  std::array<double, kNumJoints> q{};        ///< joint positions [rad]
  std::array<double, kNumJoints> current{};  ///< signed motor currents [A]
  std::array<double, kNumJoints> tau{};  ///< joint torques estimated as M = k_C i (sec 3.1) [N m]
  std::array<std::uint8_t, kNumJoints> flags{};  ///< ServoFlag bits per servo
  std::array<double, kNumBuses> stamp = {kNeverSampled, kNeverSampled};  ///< per bus [s]
  std::array<std::uint64_t, kNumBuses> count{};  ///< completed bus cycles per bus
};

/// Battery voltage and current (on-board sensor, 20 Hz).
struct PowerSample {
  double voltage = 0.0;          ///< U [V]
  double current = 0.0;          ///< I [A]
  double stamp = kNeverSampled;  ///< [s]
  std::uint64_t count = 0;       ///< samples delivered so far
};

/// An external body pose (ground truth of a simulator or a motion-capture / total station):
/// never required by the controller; used only when controller.odometry selects it, and
/// labelled as such in every output.
struct ExternalPose {
  Vec3 p_WB = Vec3::Zero();  ///< [m]
  /// orientation of B in W
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  double stamp = kNeverSampled;  ///< [s]
  bool available = false;        ///< false on a robot without an external pose source
};

/// Everything the controller reads in one control tick.
struct Measurements {
  double t = 0.0;              ///< robot clock at the tick [s]
  ImuSample imu;               ///< IMU (100 Hz)
  JointSample joints;          ///< servo buses (50 Hz each)
  PowerSample power;           ///< battery (20 Hz)
  ExternalPose external_pose;  ///< optional external pose source
};

/// A rectified stereo pair as the cameras deliver it (camera rate). The buffers belong to the
/// robot backend and stay valid until the next call that delivers a frame.
struct StereoFrame {
  const std::uint8_t* left = nullptr;   ///< left image, row-major, `channels` bytes per pixel
  const std::uint8_t* right = nullptr;  ///< right image, same layout
  int width = 0;                        ///< [px]
  int height = 0;                       ///< [px]
  int channels = 3;                     ///< 1 (gray) or 3 (RGB)
  bool bottom_up = false;               ///< rows stored bottom row first (OpenGL read-back)
  double stamp = kNeverSampled;         ///< exposure time [s]
};

/// What the controller writes each control tick: one goal position per servo.
struct JointCommands {
  std::array<double, kNumJoints> q_goal{};  ///< goal positions [rad], JointIndex order
  /// Torque enable per servo. A backend turns a servo's torque off when this is false.
  std::array<bool, kNumJoints> torque_enable = [] {
    std::array<bool, kNumJoints> on{};
    on.fill(true);
    return on;
  }();
  double stamp = 0.0;  ///< robot clock when the commands were computed [s]
  /// The controller is sitting the robot down on purpose, or has stopped it (its safe stop):
  /// a simulator then judges a fall by the tilt alone, since the body is meant to go down.
  bool safe_stop = false;
};

}  // namespace weaver::stack
