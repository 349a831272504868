#include "weaver/stack/vio_feed.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "weaver/vio/so3.h"
#include "weaver/vio/visual_inertial_odometry.h"

namespace weaver::stack {
namespace {

vio::StereoRig RigOf(const model::RobotModel& model) {
  const model::StereoIntrinsics& k = model.camera_intrinsics();
  vio::StereoRig rig;
  rig.width = k.width;
  rig.height = k.height;
  rig.fx = k.fx;
  rig.fy = k.fy;
  rig.cx = k.cx;
  rig.cy = k.cy;
  rig.baseline = k.baseline;
  // The robot model's camera frame has MuJoCo/OpenGL axes (x right, y up, looking along -z);
  // the odometry's has OpenCV axes (x right, y down, looking along +z): a half turn about x.
  Pose3 X_CglCcv = Pose3::Identity();
  X_CglCcv.linear() = Vec3(1.0, -1.0, -1.0).asDiagonal();
  rig.X_BC = model.X_BC() * X_CglCcv;
  return rig;
}

// The odometry's settings with the IMU's place on the robot: the camera mount centre, half the
// baseline to the right of the left camera (model/camera.h).
vio::VioConfig WithImuMount(vio::VioConfig config, const model::RobotModel& model) {
  const Vec3 p_BI =
      model.X_BC().translation() - Vec3(0.0, 0.5 * model.camera_intrinsics().baseline, 0.0);
  config.estimator.p_BI = {p_BI.x(), p_BI.y(), p_BI.z()};
  return config;
}

Eigen::Quaterniond QuaternionOf(const estimation::PoseEstimate& p) {
  return Eigen::Quaterniond(FromRollPitchYaw(RollPitchYaw{p.roll, p.pitch, p.yaw}));
}

}  // namespace

/// Gray images of the last frame, reused from frame to frame.
struct VioFeed::Buffers {
  cv::Mat left;
  cv::Mat right;
};

VioFeed::VioFeed(const vio::VioConfig& config, const model::RobotModel& model)
    : config_(WithImuMount(config, model)),
      odometry_(std::make_unique<vio::VisualInertialOdometry>(RigOf(model), config_)),
      buffers_(std::make_unique<Buffers>()),
      anchor_(config.correction_time) {
  const model::StereoIntrinsics& k = model.camera_intrinsics();
  buffers_->left.create(k.height, k.width, CV_8UC1);
  buffers_->right.create(k.height, k.width, CV_8UC1);
  p_BI_ = Vec3(config_.estimator.p_BI[0], config_.estimator.p_BI[1], config_.estimator.p_BI[2]);
}

VioFeed::~VioFeed() = default;

void VioFeed::set_log(vio::OdometryLogWriter* log) { odometry_->set_log(log); }

void VioFeed::Start(const estimation::PoseEstimate& start) {
  vio::NavState s;
  s.stamp = start.stamp;
  s.p_WB = start.p_WB;
  s.q_WB = QuaternionOf(start);
  odometry_->Initialize(s);
  anchor_.Reset();
  last_start_ = start.stamp;
  leg_history_[0] = LegSample{start.stamp, start.p_WB, false, 0.0};
  leg_newest_ = 0;
  leg_samples_ = 1;
  base_ = start;
  last_leg_p_ = start.p_WB;
  carry_.valid = false;
  started_ = true;
}

estimation::PoseEstimate VioFeed::Tick(const Measurements& m,
                                       const estimation::PoseEstimate& leg_pose, bool support,
                                       double carried, double dt) {
  QueueImu(m.imu);
  // One sample per instant of the leg odometry (its stamp: the buses' common instant, up to a
  // bus period behind the tick), so that the legs' velocity is timed as the feet were read.
  const LegSample& newest = leg_history_[static_cast<std::size_t>(leg_newest_)];
  if (leg_pose.stamp > newest.t) {
    leg_newest_ = (leg_newest_ + 1) % kLegHistory;
    leg_history_[static_cast<std::size_t>(leg_newest_)] =
        LegSample{leg_pose.stamp, leg_pose.p_WB, support, carried};
    leg_samples_ = std::min(leg_samples_ + 1, kLegHistory);
  }
  AdvanceBase(leg_pose, dt);
  return anchor_.Apply(BaseOf(leg_pose), dt);
}

void VioFeed::AdvanceBase(const estimation::PoseEstimate& leg_pose, double dt) {
  if (config_.between_frames == vio::BetweenFrames::kLegs) return;
  Vec3 step = Vec3::Zero();
  if (carry_.valid) {
    // The point B moves with v_WB = v_WI - R_WI (omega_I x p_BI), in the window's frame.
    step = anchor_.FixToBase((carry_.v_WI - carry_.R_WI * carry_.omega_I.cross(p_BI_)) * dt);
  } else if (leg_pose.valid) {
    step = leg_pose.p_WB - last_leg_p_;
  }
  if (leg_pose.valid) last_leg_p_ = leg_pose.p_WB;
  const Vec3 p = base_.p_WB + step;
  base_ = leg_pose;
  base_.p_WB = p;
}

const estimation::PoseEstimate& VioFeed::BaseOf(const estimation::PoseEstimate& leg_pose) const {
  return config_.between_frames == vio::BetweenFrames::kLegs ? leg_pose : base_;
}

void VioFeed::StartCarry(const vio::NavState& s) {
  if (config_.between_frames == vio::BetweenFrames::kLegs) return;
  carry_.valid = s.v_WB.allFinite() && s.v_WB.norm() < config_.estimator.max_speed;
  carry_.fix_stamp = s.stamp;
  carry_.stamp = s.stamp;
  carry_.R_WI = s.q_WB.toRotationMatrix();
  carry_.gyro_bias = s.gyro_bias;
  carry_.accel_bias = s.accel_bias;
  carry_.omega_I = last_gyro_ - s.gyro_bias;
  carry_.v_WI = s.v_WB + carry_.R_WI * carry_.omega_I.cross(p_BI_);
}

void VioFeed::QueueImu(const ImuSample& imu) {
  if (imu.count == imu_count_ || !imu.omega_I.allFinite() || !imu.f_I.allFinite()) return;
  imu_count_ = imu.count;
  // The odometry holds a sample from its stamp to the next one's: the start of the period the
  // device averaged it over.
  odometry_->QueueImu(vio::ImuMeasurement{imu.stamp - imu.period, imu.omega_I, imu.f_I});
  last_gyro_ = imu.omega_I;
  if (!carry_.valid) return;
  if (imu.stamp - carry_.fix_stamp > config_.blind_after) {
    carry_.valid = false;  // no fix for too long: the legs carry the pose
    return;
  }
  // The part of the sample's period after the instant integrated to (an instantaneous sample
  // holds from there).
  const double from =
      imu.period > 0.0 ? std::max(imu.stamp - imu.period, carry_.stamp) : carry_.stamp;
  const double h = imu.stamp - from;
  if (h <= 0.0) return;
  carry_.omega_I = imu.omega_I - carry_.gyro_bias;
  carry_.v_WI += (carry_.R_WI * (imu.f_I - carry_.accel_bias) + vio::kGravity_W) * h;
  carry_.R_WI = carry_.R_WI * vio::ExpSO3(carry_.omega_I * h);
  carry_.stamp = imu.stamp;
  if (!carry_.v_WI.allFinite() || carry_.v_WI.norm() >= config_.estimator.max_speed)
    carry_.valid = false;
}

// The stance legs' velocity over the period ending at the newest tick, in B of that tick: yaw
// errors of the leg-inertial pose cancel (the same attitude rotated the displacement into W).
// Only periods the legs supported throughout are measurements (no flight), and only those in
// which the loaded stance feet carried most of the weight (vio.leg_min_support: no sliding on
// lightly loaded feet).
bool VioFeed::QueueLegVelocity(const estimation::PoseEstimate& leg_pose) {
  if (leg_samples_ == 0) return false;
  const LegSample& newest = leg_history_[static_cast<std::size_t>(leg_newest_)];
  double carried = 0.0;
  for (int k = 0; k + 1 < leg_samples_; ++k) {
    const LegSample& later =
        leg_history_[static_cast<std::size_t>((leg_newest_ - k + kLegHistory) % kLegHistory)];
    if (!later.support) return false;
    carried += later.carried;
    const LegSample& start =
        leg_history_[static_cast<std::size_t>((leg_newest_ - k - 1 + kLegHistory) % kLegHistory)];
    const double span = newest.t - start.t;
    if (span + 1e-9 < config_.leg_velocity_period) continue;
    if (carried < config_.leg_min_support * static_cast<double>(k + 1)) {
      ++leg_velocities_unsupported_;
      return false;
    }
    vio::LegVelocity v;
    v.stamp = newest.t - 0.5 * span;
    v.span = span;
    v.v_WB_B = QuaternionOf(leg_pose).conjugate() * ((newest.p_WB - start.p_WB) / span);
    v.sigma = config_.leg_velocity_sigma;
    odometry_->QueueLegVelocity(v);
    last_leg_velocity_ = v;
    ++leg_velocities_queued_;
    return true;
  }
  return false;
}

// The navigation pose of the frame's tick (the anchor's correction in use over the legs' pose),
// moving at the legs' velocity when they gave one at this frame within the divergence speed
// (at rest otherwise), with the biases of the last frame that did not diverge.
void VioFeed::Restart(double stamp, const estimation::PoseEstimate& leg_pose, bool legs_fresh) {
  if (config_.restart_interval <= 0.0 || stamp - last_start_ < config_.restart_interval) return;
  const estimation::PoseEstimate nav =
      estimation::ApplyCorrection(anchor_.correction(), BaseOf(leg_pose));
  vio::NavState s;
  s.stamp = stamp;
  s.p_WB = nav.p_WB;
  s.q_WB = QuaternionOf(nav);
  if (legs_fresh && last_leg_velocity_.v_WB_B.norm() < config_.estimator.max_speed)
    s.v_WB = s.q_WB * last_leg_velocity_.v_WB_B;
  s.gyro_bias = odometry_->state().gyro_bias;
  s.accel_bias = odometry_->state().accel_bias;
  odometry_->Restart(s);
  anchor_.Relink();
  last_start_ = stamp;
}

bool VioFeed::Frame(const StereoFrame& frame, const estimation::PoseEstimate& leg_pose) {
  if (!started_ || frame.left == nullptr || frame.right == nullptr) return false;
  const bool legs_fresh = QueueLegVelocity(leg_pose);
  const int type = frame.channels == 3 ? CV_8UC3 : CV_8UC1;
  // The frame's buffers belong to the robot; cv::Mat headers over them copy nothing.
  const cv::Mat left(frame.height, frame.width, type, const_cast<std::uint8_t*>(frame.left));
  const cv::Mat right(frame.height, frame.width, type, const_cast<std::uint8_t*>(frame.right));
  if (frame.channels == 3) {
    cv::cvtColor(left, buffers_->left, cv::COLOR_RGB2GRAY);
    cv::cvtColor(right, buffers_->right, cv::COLOR_RGB2GRAY);
  } else {
    left.copyTo(buffers_->left);
    right.copyTo(buffers_->right);
  }
  if (frame.bottom_up) {
    cv::flip(buffers_->left, buffers_->left, 0);
    cv::flip(buffers_->right, buffers_->right, 0);
  }
  return ProcessGray(buffers_->left, buffers_->right, frame.stamp, leg_pose, legs_fresh);
}

bool VioFeed::BlindFrame(double stamp, const estimation::PoseEstimate& leg_pose) {
  if (!started_) return false;
  const bool legs_fresh = QueueLegVelocity(leg_pose);
  // Empty images: the tracker finds nothing, and the window's keyframe has the IMU and the legs.
  return ProcessGray(cv::Mat(), cv::Mat(), stamp, leg_pose, legs_fresh);
}

bool VioFeed::ProcessGray(const cv::Mat& left, const cv::Mat& right, double stamp,
                          const estimation::PoseEstimate& leg_pose, bool legs_fresh) {
  const vio::EstimatorStatus status = odometry_->ProcessFrame(left, right, stamp);
  if (status == vio::EstimatorStatus::kDiverged) {
    carry_.valid = false;
    Restart(stamp, leg_pose, legs_fresh);
    return false;
  }
  if (status == vio::EstimatorStatus::kNotInitialized ||
      status == vio::EstimatorStatus::kRejected) {
    return false;
  }
  if (status == vio::EstimatorStatus::kVisionLost && !config_.correct_when_blind) {
    // The window runs on the IMU and the legs alone: the legs carry the pose, and the next
    // frame that tracks is linked to where they brought it.
    anchor_.Relink();
    carry_.valid = false;
    return false;
  }
  const vio::NavState& s = odometry_->state();
  estimation::PoseEstimate fix = leg_pose;
  fix.p_WB = s.p_WB;
  fix.yaw = ToRollPitchYaw(s.q_WB.toRotationMatrix()).yaw;
  fix.stamp = stamp;
  if (!anchor_.Correct(BaseOf(leg_pose), fix)) return false;
  StartCarry(s);
  return true;
}

vio::VioHealth VioFeed::health(double t) const { return odometry_->health(t); }

const vio::VioCounters& VioFeed::counters() const { return odometry_->counters(); }

const vio::NavState& VioFeed::odometry_state() const { return odometry_->state(); }

}  // namespace weaver::stack
