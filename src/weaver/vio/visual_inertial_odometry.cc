#include "weaver/vio/visual_inertial_odometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/core.hpp>

#include "weaver/vio/odometry_log.h"
#include "weaver/vio/so3.h"

namespace weaver::vio {
namespace {

bool Finite(const NavState& s) {
  return s.p_WB.allFinite() && s.v_WB.allFinite() && s.q_WB.coeffs().allFinite();
}

}  // namespace

const char* VioHealthName(VioHealth health) {
  switch (health) {
    case VioHealth::kTracking:
      return "tracking";
    case VioHealth::kBlind:
      return "blind";
    case VioHealth::kLost:
      return "lost";
  }
  return "unknown";
}

VisualInertialOdometry::VisualInertialOdometry(const StereoRig& rig, const VioConfig& config)
    : rig_(rig),
      config_(config),
      tracker_(std::make_unique<FeatureTracker>(rig, config.tracker)),
      estimator_(std::make_unique<SlidingWindowEstimator>(rig, config.estimator)),
      last_features_(&empty_features_) {}

VisualInertialOdometry::~VisualInertialOdometry() = default;

void VisualInertialOdometry::set_log(OdometryLogWriter* log) {
  log_ = log;
  imu_unlogged_ = leg_unlogged_ = 0;
  if (log_ != nullptr) {
    log_->Setup(rig_, Vec3(config_.estimator.p_BI[0], config_.estimator.p_BI[1],
                           config_.estimator.p_BI[2]));
  }
}

void VisualInertialOdometry::Initialize(const NavState& start_B) {
  estimator_->Initialize(start_B);
  tracker_->Reset();
  state_ = start_B;
  imu_head_ = imu_size_ = 0;
  held_omega_I_.setZero();
  leg_head_ = leg_size_ = 0;
  counters_ = VioCounters{};
  last_features_ = &empty_features_;
  initialized_ = true;
  diverged_ = false;
  tracking_ = true;
  last_frame_stamp_ = last_tracking_stamp_ = last_imu_stamp_ = start_B.stamp;
  imu_unlogged_ = leg_unlogged_ = 0;
  if (log_ != nullptr) log_->Start(start_B, false);
}

void VisualInertialOdometry::Restart(const NavState& from_B) {
  if (!initialized_) return;
  estimator_->Initialize(from_B);
  tracker_->Reset();
  state_ = from_B;
  last_features_ = &empty_features_;
  diverged_ = false;
  ++counters_.restarts;
  if (log_ != nullptr) log_->Start(from_B, true);
}

void VisualInertialOdometry::QueueImu(const ImuMeasurement& m) {
  if (imu_size_ == kImuRing) {
    imu_head_ = (imu_head_ + 1) % kImuRing;
    --imu_size_;
    ++counters_.imu_dropped;
  }
  imu_ring_[static_cast<std::size_t>((imu_head_ + imu_size_) % kImuRing)] = m;
  ++imu_size_;
  ++counters_.imu_queued;
  imu_unlogged_ = std::min(imu_unlogged_ + 1, imu_size_);
}

void VisualInertialOdometry::QueueLegVelocity(const LegVelocity& v) {
  if (leg_size_ == kLegRing) {
    leg_head_ = (leg_head_ + 1) % kLegRing;
    --leg_size_;
    ++counters_.legs_dropped;
  }
  leg_ring_[static_cast<std::size_t>((leg_head_ + leg_size_) % kLegRing)] = v;
  ++leg_size_;
  leg_unlogged_ = std::min(leg_unlogged_ + 1, leg_size_);
}

void VisualInertialOdometry::LogQueued() {
  for (int k = imu_size_ - imu_unlogged_; k < imu_size_; ++k)
    log_->Imu(imu_ring_[static_cast<std::size_t>((imu_head_ + k) % kImuRing)]);
  for (int k = leg_size_ - leg_unlogged_; k < leg_size_; ++k)
    log_->Leg(leg_ring_[static_cast<std::size_t>((leg_head_ + k) % kLegRing)]);
  imu_unlogged_ = leg_unlogged_ = 0;
}

Mat3 VisualInertialOdometry::DrainUpTo(double stamp) {
  // The gyro is held from each sample's stamp to the next one's (zero-order hold, as the
  // estimator integrates it), the last one up to the frame; the IMU axes are the body's.
  Mat3 R_BprevB = Mat3::Identity();
  const auto hold_until = [&](double t) {
    if (t <= last_imu_stamp_) return;
    R_BprevB = R_BprevB * ExpSO3((held_omega_I_ - state_.gyro_bias) * (t - last_imu_stamp_));
    last_imu_stamp_ = t;
  };
  while (imu_size_ > 0) {
    const ImuMeasurement& m = imu_ring_[static_cast<std::size_t>(imu_head_)];
    if (m.stamp > stamp) break;
    hold_until(m.stamp);
    held_omega_I_ = m.omega_I;
    estimator_->AddImu(m);
    imu_head_ = (imu_head_ + 1) % kImuRing;
    --imu_size_;
  }
  hold_until(stamp);
  while (leg_size_ > 0) {
    const LegVelocity& v = leg_ring_[static_cast<std::size_t>(leg_head_)];
    if (v.stamp > stamp) break;
    estimator_->AddLegVelocity(v);
    leg_head_ = (leg_head_ + 1) % kLegRing;
    --leg_size_;
  }
  return R_BprevB;
}

EstimatorStatus VisualInertialOdometry::ProcessFrame(const cv::Mat& left_gray,
                                                     const cv::Mat& right_gray, double stamp) {
  if (!initialized_) return EstimatorStatus::kNotInitialized;
  if (log_ != nullptr) {
    LogQueued();
    log_->Frame(left_gray, right_gray, stamp);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Mat3 R_BprevB = DrainUpTo(stamp);
  // The tracker's prior: a bearing in the current left camera, in the previous one.
  const Mat3 R_BC = rig_.X_BC.linear();
  const Mat3 R_CprevC = R_BC.transpose() * R_BprevB * R_BC;
  const FrameFeatures& features = tracker_->Track(left_gray, right_gray, stamp, &R_CprevC);
  last_features_ = &features;
  const EstimatorStatus status = estimator_->AddFrame(features);
  ++counters_.frames;
  counters_.leg_factor_frames = static_cast<std::uint64_t>(estimator_->counters().leg_factors);
  counters_.leg_disagreements =
      static_cast<std::uint64_t>(estimator_->counters().leg_disagreements);
  counters_.features_tracked += static_cast<std::uint64_t>(features.tracked);
  counters_.features_rejected += static_cast<std::uint64_t>(features.rejected);
  counters_.features_detected += static_cast<std::uint64_t>(features.detected);
  counters_.features_lost += static_cast<std::uint64_t>(features.lost);
  counters_.features += features.features.size();
  for (const FeatureObservation& f : features.features)
    counters_.stereo_matched += f.disparity > 0.0;
  counters_.stereo_ambiguous += static_cast<std::uint64_t>(features.stereo_ambiguous);
  counters_.stereo_no_round_trip += static_cast<std::uint64_t>(features.stereo_no_round_trip);
  counters_.stereo_refine_failed += static_cast<std::uint64_t>(features.stereo_refine_failed);
  last_frame_stamp_ = stamp;
  const bool was_tracking = tracking_;
  switch (status) {
    case EstimatorStatus::kOk:
      tracking_ = true;
      last_tracking_stamp_ = stamp;
      break;
    case EstimatorStatus::kVisionLost:
      tracking_ = false;
      ++counters_.blind_frames;
      break;
    case EstimatorStatus::kDiverged:
      diverged_ = true;
      ++counters_.diverged;
      break;
    default:
      break;
  }
  if (was_tracking && !tracking_) ++counters_.tracking_losses;
  if (!diverged_ && Finite(estimator_->latest())) state_ = estimator_->latest();
  const Vec3 leg_bias = estimator_->leg_bias();
  counters_.leg_bias_forward_sum += leg_bias.x();
  counters_.leg_bias_lateral_sum += leg_bias.y();
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  counters_.frame_ms_sum += ms;
  counters_.frame_ms_max = std::max(counters_.frame_ms_max, ms);
  if (log_ != nullptr) log_->Result(status, state_);
  return status;
}

VioHealth VisualInertialOdometry::health(double t) const {
  if (!initialized_ || diverged_) return VioHealth::kLost;
  const double since_tracking = t - last_tracking_stamp_;
  if (since_tracking > config_.max_blind_time) return VioHealth::kLost;
  return tracking_ && since_tracking <= config_.blind_after ? VioHealth::kTracking
                                                            : VioHealth::kBlind;
}

}  // namespace weaver::vio
