#pragma once
/// The data that flows through the stereo-visual-inertial-leg odometry (module vio): what the
/// feature front end hands the sliding-window estimator, and the inertial and leg measurements
/// the estimator fuses with it. Frames: W world (z up), B body, I IMU (axes along B, at p_BI),
/// C left camera optical frame (x right, y down, z forward; OpenCV convention), X_BC its pose
/// in B. Units SI; pixels in OpenCV convention (u right, v down, origin at the top-left pixel
/// centre).

#include <cstdint>
#include <vector>

#include "weaver/common/types.h"

namespace weaver::vio {

/// A rectified stereo pair's geometry: pinhole intrinsics shared by both cameras, the baseline
/// (right camera at +baseline along x_C of the left one), and the left camera's pose in B.
struct StereoRig {
  int width = 320;                 ///< [px]
  int height = 240;                ///< [px]
  double fx = 207.85;              ///< [px]
  double fy = 207.85;              ///< [px]
  double cx = 159.5;               ///< [px]
  double cy = 119.5;               ///< [px]
  double baseline = 0.1;           ///< [m]
  Pose3 X_BC = Pose3::Identity();  ///< left camera in B
};

/// One raw IMU sample in I: gyro rate and specific force (acceleration minus gravity).
struct ImuMeasurement {
  /// Start of the interval the sample stands for [s]: the estimator holds it from this stamp
  /// to the next sample's (zero-order hold), so an averaging IMU's sample is stamped with the
  /// start of its averaging period.
  double stamp = 0.0;
  Vec3 omega_I = Vec3::Zero();  ///< [rad/s]
  Vec3 f_I = Vec3::Zero();      ///< [m/s^2]
};

/// The body velocity the stance legs give (leg kinematics: a stance foot does not move in W, so
/// v_WB_B = -(d/dt p_BF + omega_B x p_BF)), averaged over the stance feet of one interval.
struct LegVelocity {
  double stamp = 0.0;          ///< middle of the interval it was averaged over [s]
  double span = 0.0;           ///< length of that interval [s]
  Vec3 v_WB_B = Vec3::Zero();  ///< velocity of B in W, expressed in B [m/s]
  double sigma = 0.05;         ///< std per axis [m/s] (grows with slip and few feet)
  int num_stance = 0;          ///< stance feet that contributed
};

/// One tracked feature in one stereo frame. `id` is stable across frames while the track
/// lives; a new id is a new landmark.
struct FeatureObservation {
  std::uint64_t id = 0;
  Vec2 uv_left = Vec2::Zero();  ///< [px] in the left image
  /// Disparity u_left - u_right [px] of a left-right match on the same row (rectified pair);
  /// <= 0 when the right image gave no match.
  double disparity = -1.0;
};

/// What the front end hands the estimator for one stereo frame.
struct FrameFeatures {
  double stamp = 0.0;  ///< exposure time [s]
  std::vector<FeatureObservation> features;
  int tracked = 0;   ///< features carried over from the previous frame
  int detected = 0;  ///< new features detected in this frame
  int rejected = 0;  ///< tracks dropped as outliers in this frame (patch checks, RANSAC)
  int lost = 0;      ///< tracks KLT lost (no convergence, forward-backward, left the image)
  /// Left-right matches refused by the stereo checks (row, disparity range, round trip,
  /// uniqueness, shape); those features stay, with disparity <= 0. The sum of the reasons below.
  int stereo_rejected = 0;
  int stereo_ambiguous = 0;      ///< best SAD along the row not unique (repeated texture)
  int stereo_no_round_trip = 0;  ///< the right patch's best match is another left patch
  int stereo_refine_failed = 0;  ///< sub-pixel refinement failed (correlation, shape, row)
};

/// Navigation state of B: pose, velocity, and the IMU biases.
struct NavState {
  double stamp = 0.0;        ///< [s]
  Vec3 p_WB = Vec3::Zero();  ///< [m]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Vec3 v_WB = Vec3::Zero();        ///< velocity of B in W [m/s]
  Vec3 gyro_bias = Vec3::Zero();   ///< [rad/s]
  Vec3 accel_bias = Vec3::Zero();  ///< [m/s^2]
};

/// Counters of the odometry (visual_inertial_odometry.h) since its Initialize (a Restart keeps
/// them); every run reports them.
struct VioCounters {
  std::uint64_t frames = 0;             ///< stereo frames processed
  std::uint64_t blind_frames = 0;       ///< frames with too few features (IMU and legs only)
  std::uint64_t leg_factor_frames = 0;  ///< frames whose keyframe got a leg velocity factor
  std::uint64_t diverged = 0;           ///< frames the estimator judged diverged
  std::uint64_t leg_disagreements = 0;  ///< of those, the window disagreeing with the legs
  std::uint64_t restarts = 0;           ///< Restart calls after a divergence
  std::uint64_t imu_queued = 0;         ///< IMU samples queued
  std::uint64_t imu_dropped = 0;        ///< IMU samples lost to a full ring
  std::uint64_t legs_dropped = 0;       ///< leg velocities lost to a full ring
  std::uint64_t tracking_losses = 0;    ///< transitions from tracking to blind
  std::uint64_t features_tracked = 0;   ///< sum over frames of features carried over
  std::uint64_t features_rejected = 0;  ///< sum over frames of outliers dropped
  std::uint64_t features_detected = 0;  ///< sum over frames of new features
  std::uint64_t features_lost = 0;      ///< sum over frames of tracks KLT lost
  std::uint64_t features = 0;           ///< sum over frames of features handed on
  std::uint64_t stereo_matched = 0;     ///< of those, with a left-right match
  /// Sums over frames of FrameFeatures' refused left-right matches, by reason.
  std::uint64_t stereo_ambiguous = 0;
  std::uint64_t stereo_no_round_trip = 0;
  std::uint64_t stereo_refine_failed = 0;
  /// The estimator's legs' bias b_L (sliding_window_estimator.h) after each frame, summed over
  /// frames, forward and lateral in B [m/s].
  double leg_bias_forward_sum = 0.0;
  double leg_bias_lateral_sum = 0.0;
  double frame_ms_sum = 0.0;  ///< wall time of ProcessFrame, summed [ms]
  double frame_ms_max = 0.0;  ///< its maximum [ms]
};

}  // namespace weaver::vio
