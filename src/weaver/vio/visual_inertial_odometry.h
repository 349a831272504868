#pragma once
/// The stereo-visual-inertial-leg odometry as the controller uses it: the feature front end
/// (feature_tracker.h) and the sliding-window estimator (sliding_window_estimator.h) behind
/// two rates.
///
///  - Control rate (inside the tick): QueueImu and QueueLegVelocity copy samples into fixed
///    rings. No heap, no throw.
///  - Camera rate (outside the tick): ProcessFrame drains the rings into the estimator, tracks
///    the stereo pair (with the gyro's rotation since the last frame as the tracker's prior),
///    and solves the window. It may allocate.
///
/// Health: tracking while frames give enough features; blind while they do not (the window
/// then runs on the IMU and the legs alone, so the estimate survives high grass, a blank wall
/// or the dark); lost when it diverged, was never started, or has been blind or without frames
/// for longer than max_blind_time. A lost odometry is the controller's cue for a safe stop.
/// After a divergence the controller may Restart the window from its own navigation pose
/// (stack/vio_feed.h says when).

#include <array>
#include <cstdint>
#include <memory>

#include "weaver/vio/feature_tracker.h"
#include "weaver/vio/sliding_window_estimator.h"
#include "weaver/vio/vio_config.h"
#include "weaver/vio/vio_types.h"

namespace cv {
class Mat;
}  // namespace cv

namespace weaver::vio {

class OdometryLogWriter;

/// Name of a VioHealth for logs and summary.json.
const char* VioHealthName(VioHealth health);

/// The odometry (see the file comment).
class VisualInertialOdometry {
 public:
  /// Capacity of the IMU ring: 10 s at 100 Hz, far more than a frame period.
  static constexpr int kImuRing = 1024;
  /// Capacity of the leg velocity ring.
  static constexpr int kLegRing = 256;

  /// Setup (allocates).
  VisualInertialOdometry(const StereoRig& rig, const VioConfig& config);
  ~VisualInertialOdometry();
  VisualInertialOdometry(const VisualInertialOdometry&) = delete;
  VisualInertialOdometry& operator=(const VisualInertialOdometry&) = delete;

  /// Records every call from now on into `log` (odometry_log.h; nullptr: stop), written at
  /// camera rate: the samples queued since the last frame go out with the next frame. Give it
  /// before Initialize, so that a replay starts where the odometry did. `log` must outlive its
  /// use here.
  void set_log(OdometryLogWriter* log);
  /// Starts at a known state of B (the start of the course); clears the rings and tracks.
  void Initialize(const NavState& start_B);
  /// After a divergence: starts the window and the tracks again at `from_B` (the stamp of the
  /// frame that diverged or later), keeping the rings, the counters and the blind clock.
  void Restart(const NavState& from_B);
  /// Control rate: one IMU sample (no heap; the oldest is dropped when the ring is full).
  void QueueImu(const ImuMeasurement& m);
  /// Control rate: one stance-leg velocity (no heap).
  void QueueLegVelocity(const LegVelocity& v);
  /// Camera rate: one rectified gray stereo pair (8-bit, top row first) exposed at `stamp`.
  /// Returns the estimator's status for the frame.
  EstimatorStatus ProcessFrame(const cv::Mat& left_gray, const cv::Mat& right_gray, double stamp);

  /// State of B at the newest frame (valid once initialised).
  const NavState& state() const { return state_; }
  /// Health at robot time `t` (blind time counts from the last frame that tracked).
  VioHealth health(double t) const;
  /// Features of the last frame.
  const FrameFeatures& last_features() const { return *last_features_; }
  /// Counters since Initialize.
  const VioCounters& counters() const { return counters_; }
  /// Whether Initialize was called.
  bool initialized() const { return initialized_; }
  /// Whether the last frame diverged (and no Restart followed).
  bool diverged() const { return diverged_; }

 private:
  /// Hands the queued samples up to `stamp` to the estimator; returns the rotation of B from
  /// the last frame to this one by the bias-corrected gyro (R_BprevB).
  Mat3 DrainUpTo(double stamp);
  /// Writes the samples queued since the last frame to the log.
  void LogQueued();

  StereoRig rig_;
  VioConfig config_;
  std::unique_ptr<FeatureTracker> tracker_;
  std::unique_ptr<SlidingWindowEstimator> estimator_;
  std::array<ImuMeasurement, kImuRing> imu_ring_{};
  int imu_head_ = 0;  ///< index of the oldest sample
  int imu_size_ = 0;
  std::array<LegVelocity, kLegRing> leg_ring_{};
  int leg_head_ = 0;
  int leg_size_ = 0;
  double last_imu_stamp_ = 0.0;       ///< the gyro prior is integrated up to here [s]
  Vec3 held_omega_I_ = Vec3::Zero();  ///< the rate held from the last sample handed on
  NavState state_;
  VioCounters counters_;
  const FrameFeatures* last_features_;
  FrameFeatures empty_features_;
  bool initialized_ = false;
  bool diverged_ = false;
  bool tracking_ = false;
  double last_frame_stamp_ = 0.0;
  double last_tracking_stamp_ = 0.0;
  OdometryLogWriter* log_ = nullptr;
  int imu_unlogged_ = 0;  ///< the newest ring entries not yet in the log
  int leg_unlogged_ = 0;
};

}  // namespace weaver::vio
