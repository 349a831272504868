#pragma once
/// The controller's side of the stereo-visual-inertial-leg odometry (controller.odometry: vio):
/// what it hands the odometry at control rate and at camera rate, and how the odometry's
/// camera-rate fixes become the control-rate navigation pose.
///
///   tick:  the IMU sample (when a new one arrived) is queued and the leg-inertial pose is
///          kept in a fixed history; the navigation pose is the base pose under the
///          OdometryAnchor's correction. The base takes roll, pitch and yaw from the
///          leg-inertial pose; its position moves (vio.between_frames: imu) with the
///          window's velocity at its last fix, carried on sample by sample with the IMU's
///          bias-corrected specific force and rate, or (legs, and with imu while no fix of
///          the last vio.blind_after is held, or after a restart) with the leg-inertial
///          displacement. So between frames the pose does not run ahead where the feet slide.
///   frame: the stance legs' body velocity over the vio.leg_velocity_period that ends at the
///          frame's tick (leg-inertial displacement, expressed in B) is queued, so that every
///          keyframe whose period the legs supported, carrying vio.leg_min_support of the
///          robot's weight on average, gets its leg factor; then the RGB pair is
///          converted to gray and run through the odometry; its pose of B at the frame
///          corrects the anchor against the base pose of the same tick, and its velocity,
///          attitude and biases restart the carry between frames.
///          When the window diverges (vio/sliding_window_estimator.h: a failed solve, a state
///          out of bounds, or a spell of disagreeing with the legs), it starts again from the
///          navigation pose of the frame's tick, at the legs' velocity and the last good
///          biases, and the next fix is linked to the pose (OdometryAnchor::Relink): the
///          restart moves nothing the path follower sees. A window that diverges again within
///          vio.restart_interval of its last start stays lost.
///          With vio.correct_when_blind off, a frame with too few features corrects nothing:
///          the legs carry the pose through a blind spell, and the next frame that tracks is
///          linked to the pose the legs reached (OdometryAnchor::Relink), so that only the
///          window's motion between tracking frames moves the pose.
///
/// The tick side allocates nothing and throws nothing.

#include <array>
#include <memory>

#include "weaver/common/angles.h"
#include "weaver/estimation/odometry_anchor.h"
#include "weaver/model/robot_model.h"
#include "weaver/stack/measurements.h"
#include "weaver/vio/vio_config.h"
#include "weaver/vio/vio_types.h"

namespace cv {
class Mat;
}  // namespace cv

namespace weaver::vio {
class OdometryLogWriter;
class VisualInertialOdometry;
struct VioCounters;
}  // namespace weaver::vio

namespace weaver::stack {

/// The feed (see the file comment).
class VioFeed {
 public:
  /// Setup (allocates the odometry and the gray buffers).
  VioFeed(const vio::VioConfig& config, const model::RobotModel& model);
  ~VioFeed();
  VioFeed(const VioFeed&) = delete;
  VioFeed& operator=(const VioFeed&) = delete;

  /// Records the odometry's calls into `log` (vio/odometry_log.h; before Start).
  void set_log(vio::OdometryLogWriter* log);
  /// Starts the odometry at `start` (pose of B; roll and pitch from the IMU), at rest.
  void Start(const estimation::PoseEstimate& start);
  /// One tick: queues the IMU and keeps the leg-inertial pose `leg_pose` (a new sample only
  /// when its stamp, the instant the feet were read at, advanced); returns the navigation pose.
  /// `support`: the leg odometry's last step had a stance foot at both of its instants (its
  /// displacement is a measurement); `carried`: the share of the robot's weight on the loaded
  /// stance feet at this tick (vio.leg_min_support). The odometry gets the device's gyro even
  /// where the supervisor replaced it for the controller (docs/vio.md, "A glitch on the
  /// joints").
  estimation::PoseEstimate Tick(const Measurements& m, const estimation::PoseEstimate& leg_pose,
                                bool support, double carried, double dt);
  /// Queues the IMU's sample alone (when a new one arrived and is finite): also for a tick
  /// whose joint readings were rejected, so that the odometry's IMU stream has no gap.
  void QueueImu(const ImuSample& imu);
  /// One stereo frame (camera rate), taken at the tick whose leg-inertial pose is `leg_pose`.
  /// Returns whether the frame was used.
  bool Frame(const StereoFrame& frame, const estimation::PoseEstimate& leg_pose);
  /// A frame period whose pair is unusable (a frozen camera, a wrong size): the window takes a
  /// keyframe at `stamp` on the IMU and the legs alone, as for a camera that sees nothing, so
  /// that it never has to bridge a long gap with the IMU. Returns whether the pose was corrected.
  bool BlindFrame(double stamp, const estimation::PoseEstimate& leg_pose);

  /// Health at robot time t.
  vio::VioHealth health(double t) const;
  /// The odometry's counters.
  const vio::VioCounters& counters() const;
  /// The odometry's state of B at its newest frame (for logs and tests).
  const vio::NavState& odometry_state() const;
  /// Whether Start was called.
  bool started() const { return started_; }
  /// The legs' velocity queued last (valid once leg_velocities_queued() > 0), for evaluation
  /// against the truth (experiments/leg_velocity_check.h).
  const vio::LegVelocity& last_leg_velocity() const { return last_leg_velocity_; }
  /// How many leg velocities were queued.
  std::uint64_t leg_velocities_queued() const { return leg_velocities_queued_; }
  /// How many were not, because the stance feet carried too little of the weight.
  std::uint64_t leg_velocities_unsupported() const { return leg_velocities_unsupported_; }

 private:
  struct Buffers;
  vio::VioConfig config_;
  std::unique_ptr<vio::VisualInertialOdometry> odometry_;
  std::unique_ptr<Buffers> buffers_;
  estimation::OdometryAnchor anchor_;
  bool started_ = false;
  double last_start_ = 0.0;  ///< stamp of the Start or the last Restart [s]
  std::uint64_t imu_count_ = 0;

  /// One tick of the leg-inertial pose: its time, position, whether the legs supported the
  /// step from the previous tick to this one, and the share of the weight they carried.
  struct LegSample {
    double t = 0.0;
    Vec3 p_WB = Vec3::Zero();
    bool support = false;
    double carried = 0.0;
  };
  /// Ticks of history: vio.leg_velocity_period (at most 1 s) at control rates up to 500 Hz.
  static constexpr int kLegHistory = 512;
  /// Queues the legs' velocity over the period ending at the newest tick, when they supported
  /// all of it and carried vio.leg_min_support of the weight on average; `leg_pose` is that
  /// tick's pose. Returns whether one was queued.
  bool QueueLegVelocity(const estimation::PoseEstimate& leg_pose);
  /// After a divergence at `stamp`, taken at the tick whose leg-inertial pose is `leg_pose`.
  void Restart(double stamp, const estimation::PoseEstimate& leg_pose, bool legs_fresh);
  /// The window's frame at `stamp` (gray images; empty ones: a blind frame) and what follows
  /// from its status: restart, relink or correction. Returns whether the pose was corrected.
  bool ProcessGray(const cv::Mat& left, const cv::Mat& right, double stamp,
                   const estimation::PoseEstimate& leg_pose, bool legs_fresh);
  /// The base pose of this tick (file comment), from the leg-inertial `leg_pose`.
  void AdvanceBase(const estimation::PoseEstimate& leg_pose, double dt);
  /// The pose the anchor corrects: the base, or the leg-inertial pose itself (legs).
  const estimation::PoseEstimate& BaseOf(const estimation::PoseEstimate& leg_pose) const;
  /// Starts carrying the window's state `s` (its newest frame) on with the IMU.
  void StartCarry(const vio::NavState& s);

  /// The window's velocity of I at its last fix, carried on with the IMU's samples.
  struct Carry {
    bool valid = false;
    double fix_stamp = 0.0;          ///< stamp of the fix it started from [s]
    double stamp = 0.0;              ///< integrated up to this instant [s]
    Mat3 R_WI = Mat3::Identity();    ///< attitude of I (axes along B)
    Vec3 v_WI = Vec3::Zero();        ///< velocity of I in W [m/s]
    Vec3 omega_I = Vec3::Zero();     ///< bias-corrected rate of the newest sample [rad/s]
    Vec3 gyro_bias = Vec3::Zero();   ///< the fix's [rad/s]
    Vec3 accel_bias = Vec3::Zero();  ///< the fix's [m/s^2]
  };
  Carry carry_;
  Vec3 p_BI_ = Vec3::Zero();        ///< the IMU's place in B [m]
  Vec3 last_gyro_ = Vec3::Zero();   ///< raw rate of the newest IMU sample [rad/s]
  estimation::PoseEstimate base_;   ///< the base pose of the newest tick
  Vec3 last_leg_p_ = Vec3::Zero();  ///< the leg-inertial position of the newest tick

  std::array<LegSample, kLegHistory> leg_history_{};
  int leg_newest_ = -1;  ///< index of the newest sample
  int leg_samples_ = 0;  ///< samples held
  vio::LegVelocity last_leg_velocity_;
  std::uint64_t leg_velocities_queued_ = 0;
  std::uint64_t leg_velocities_unsupported_ = 0;
};

}  // namespace weaver::stack
