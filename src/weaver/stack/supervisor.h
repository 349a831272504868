#pragma once
/// The controller's first stage, Supervise (issue 14): watches what crosses the robot
/// interface for faults, logs each one with its time, and decides the response. It knows
/// nothing of how a fault came about (an injected one or a real one look the same):
///
///   symptom                                   response
///   no valid stereo frame for camera_timeout  terrain perception falls back to proprioception
///   a frame whose stamp does not advance      the frame is not used (frozen camera)
///   IMU older than stale_timeout              safe stop (sit down, torque off)
///   gyro disagrees with the attitude's rate   the attitude's rate replaces the gyro
///   a servo without reply                     ride through (the bus retries next cycle)
///   a bus older than stale_timeout            safe stop
///   servo error bit or torque dropped         safe stop (a five-legged gait is not built)
///   NaN or out-of-range reading               tick rejected, goals held; safe stop when it
///                                             lasts longer than stale_timeout
///   battery sensor older than power_timeout   logged (the controller does not use it)
///   visual-inertial odometry lost             safe stop (controller.odometry: vio; the
///                                             odometry's own bound, vio.max_blind_time)
///
/// No heap, no throw: the event log has a fixed capacity and counts what did not fit.

#include <array>
#include <cstdint>

#include "weaver/common/types.h"
#include "weaver/model/robot_model.h"
#include "weaver/stack/faults.h"
#include "weaver/stack/measurements.h"
#include "weaver/stack/stack_config.h"

namespace weaver::stack {

/// What the supervisor decided for this tick.
struct SupervisorDecision {
  bool reject_tick = false;                 ///< measurements unusable: hold the last goals
  bool out_of_range = false;                ///< ... because a reading was out of range (not NaN)
  bool camera_fallback = false;             ///< use proprioceptive perception only
  bool gyro_from_attitude = false;          ///< replace the gyro by the attitude's rate
  Vec3 omega_from_attitude = Vec3::Zero();  ///< body rate from successive attitudes [rad/s]
  bool safe_stop = false;                   ///< sit down and turn torque off (latched)
  /// The IMU's sample is finite and in range: the odometry integrates it even on a rejected
  /// tick (a glitch on a joint bus must not cut the IMU stream).
  bool imu_usable = false;
};

/// Capacity of the event log.
inline constexpr int kMaxFaultEvents = 64;

/// Fault monitor of the controller (see the file comment).
class Supervisor {
 public:
  /// `uses_camera`: the adaptation mode reads the stereo perception (a lost camera matters).
  Supervisor(const ControllerConfig& config, const model::RobotModel& model, bool uses_camera);

  /// One tick: checks the measurements and returns the decision (safe_stop stays latched).
  const SupervisorDecision& Update(const Measurements& m);
  /// One stereo frame: `valid` as judged by the exteroceptive perception. Returns false when
  /// the frame must not be used (frozen: its stamp did not advance).
  bool OnStereoFrame(double stamp, double t);
  /// Reports the perception's verdict on a frame that was used.
  void OnStereoResult(bool valid, double t);
  /// The navigation odometry is lost (diverged, or blind beyond its bound): a safe stop.
  void OnOdometryLost(double t);

  /// The detections so far, in order (at most kMaxFaultEvents).
  const std::array<FaultEvent, kMaxFaultEvents>& events() const { return events_; }
  int num_events() const { return num_events_; }
  /// Events that did not fit into the log.
  std::uint64_t events_dropped() const { return events_dropped_; }
  /// Why and when the safe stop was decided (valid when decision().safe_stop).
  Detection stop_reason() const { return stop_reason_; }
  double stop_time() const { return stop_time_; }
  const SupervisorDecision& decision() const { return decision_; }

 private:
  // Raises (logs on the rising edge) or clears a symptom at `where`.
  void Set(Detection d, bool active, int where, Response r, double t);
  void Stop(Detection d, double t);
  void CheckImu(const Measurements& m);
  void CheckJoints(const Measurements& m);
  bool ReadingsUsable(const Measurements& m);
  void CheckCamera(double t);

  ControllerConfig config_;
  std::array<model::JointLimit, kNumJoints> limits_{};
  bool uses_camera_ = false;
  SupervisorDecision decision_;
  std::array<FaultEvent, kMaxFaultEvents> events_{};
  int num_events_ = 0;
  std::uint64_t events_dropped_ = 0;
  std::array<bool, kNumDetections> active_{};
  Detection stop_reason_ = Detection::kImuLost;
  double stop_time_ = 0.0;
  // IMU: count at the last fresh stamp, previous attitude, gyro residual (low-passed).
  std::uint64_t imu_fresh_count_ = 0;
  double imu_prev_stamp_ = kNeverSampled;
  Eigen::Quaterniond imu_prev_q_ = Eigen::Quaterniond::Identity();
  Vec3 gyro_residual_ = Vec3::Zero();
  // Rejected ticks: since when the readings have been unusable.
  double unusable_since_ = -1.0;
  // Camera: last frame stamp, last valid frame.
  double last_frame_stamp_ = kNeverSampled;
  double last_valid_frame_t_ = 0.0;
  std::array<double, kNumJoints> no_reply_since_{};  ///< last tick each servo answered [s]
};

}  // namespace weaver::stack
