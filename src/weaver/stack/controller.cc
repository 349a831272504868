#include "weaver/stack/controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "weaver/common/angles.h"
#include "weaver/control/impedance_controller.h"
#include "weaver/control/inclination_controller.h"
#include "weaver/control/stability_margin.h"
#include "weaver/stack/vio_feed.h"
#include "weaver/vio/visual_inertial_odometry.h"

namespace weaver::stack {

namespace {

template <std::size_t N>
bool Finite(const std::array<double, N>& a) {
  for (double x : a) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

bool UsesCamera(adaptation::AdaptationMode mode) {
  return mode == adaptation::AdaptationMode::kExteroceptive ||
         mode == adaptation::AdaptationMode::kCombined;
}

// The adaptation used while the camera is lost: proprioception in place of the camera modes.
adaptation::AdaptationConfig ProprioceptiveFallback(adaptation::AdaptationConfig config) {
  if (UsesCamera(config.mode)) config.mode = adaptation::AdaptationMode::kProprioceptive;
  return config;
}

// The external pose of the measurements (valid only when available and finite).
estimation::PoseEstimate ExternalPoseOf(const Measurements& m) {
  const ExternalPose& ext = m.external_pose;
  estimation::PoseEstimate external;
  if (ext.available && ext.p_WB.allFinite() && ext.q_WB.coeffs().allFinite()) {
    const RollPitchYaw rpy = ToRollPitchYaw(ext.q_WB.toRotationMatrix());
    external.p_WB = ext.p_WB;
    external.roll = rpy.roll;
    external.pitch = rpy.pitch;
    external.yaw = rpy.yaw;
    external.stamp = m.t;
    external.valid = true;
  }
  return external;
}

// Time the safe stop holds the sitting goals before it turns torque off [s] (chosen: the
// servos' position loop settles within it at the sit ramp's speed).
constexpr double kSitSettle = 0.5;

PerLeg<Vec3> StanceFeet(const model::RobotModel& model) {
  PerLeg<Vec3> p;
  for (LegId leg : kAllLegs) p[leg] = model.p_BF_stance(leg);
  return p;
}

}  // namespace

Controller::Controller(const StackConfig& config, const model::RobotModel& model)
    : config_(config),
      model_(model),
      weight_(model.total_mass() * kGravity),
      follower_(config.path_follower),
      stride_(config.gait, StanceFeet(model)),
      proprio_(config.proprioceptive),
      extero_(std::make_unique<perception::ExteroceptivePerception>(config.exteroceptive)),
      terrain_map_(config.terrain_map),
      inclination_(std::make_unique<control::InclinationController>(config.inclination, model)),
      aligned_feet_(config.controller.stale_timeout),
      supervisor_(config.controller, model, UsesCamera(config.adaptation.mode)),
      proprio_fallback_(ProprioceptiveFallback(config.adaptation)) {
  const auto sitting = kinematics::SittingGoals(config.robot, config.controller.sit_height);
  if (!sitting) {
    throw ConfigError("controller config", {"controller.sit_height: value '" +
                                            std::to_string(config.controller.sit_height) +
                                            "' puts the nominal footholds out of the legs' reach"});
  }
  sitting_goals_ = *sitting;
  for (auto& imp : impedance_)
    imp = std::make_unique<control::ImpedanceController>(config.impedance);
  // Standing posture: nominal stance, feet oriented as the inclination controller does on
  // level ground (force ellipsoid aligned with gravity) or tarsus vertical without it.
  for (LegId leg : kAllLegs) {
    const kinematics::FootOrientation o = config_.controller.inclination_enabled
                                              ? inclination_->output().foot_orientation[leg]
                                              : kinematics::FootOrientation{};
    data_.foot_orientation[leg] = o;
    const kinematics::IkResult ik =
        kinematics::SolveLegIk(model_.leg_geometry(), model_.p_LF_stance(leg), o);
    for (int j = 0; j < kJointsPerLeg; ++j) {
      standing_goals_[static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)))] = ik.q[j];
    }
  }
  commands_.q_goal = standing_goals_;
  if (config_.controller.runs_vio()) vio_feed_ = std::make_unique<VioFeed>(config_.vio, model_);
  stride_out_ = gait::StrideOutput{};
  for (LegId leg : kAllLegs) stride_out_.p_BF_ref[leg] = model_.p_BF_stance(leg);
}

Controller::~Controller() = default;

void Controller::SetPath(const std::vector<Vec2>& waypoints_W) { follower_.SetPath(waypoints_W); }

bool Controller::set_vio_log(vio::OdometryLogWriter* log) {
  if (!vio_feed_) return false;
  vio_feed_->set_log(log);
  return true;
}

void Controller::SetInitialPose(const estimation::PoseEstimate& initial) {
  leg_odometry_.Reset(initial);
  aligned_feet_.Reset();
  if (vio_feed_) vio_feed_->Start(initial);
  odometry_started_ = true;
}

template <class F>
void Controller::Timed(ControllerStage id, F&& stage) {
  if (stage_times_ == nullptr) {
    stage();
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  stage();
  const auto t1 = std::chrono::steady_clock::now();
  (*stage_times_)[static_cast<std::size_t>(id)] =
      std::chrono::duration<double, std::micro>(t1 - t0).count();
}

ControllerStatus Controller::Update(const Measurements& m, double dt) {
  if (stage_times_ != nullptr) stage_times_->fill(0.0);
  ++faults_.ticks;
  const double joint_stamp = std::min(m.joints.stamp[0], m.joints.stamp[1]);
  if (m.t - joint_stamp > config_.controller.stale_timeout) ++faults_.stale_joints;
  if (m.t - m.imu.stamp > config_.controller.stale_timeout) ++faults_.stale_imu;
  // Supervise: faults decide what this tick may do.
  Timed(ControllerStage::kSupervise, [&] { supervisor_.Update(m); });
  const SupervisorDecision& decision = supervisor_.decision();
  if (decision.safe_stop) {
    SafeStop(m.t);
    return ControllerStatus::kStopping;
  }
  if (decision.reject_tick || !(dt > 0.0)) {
    if (decision.reject_tick && decision.out_of_range) {
      ++faults_.out_of_range_rejected;
    } else {
      ++faults_.nan_rejected;
    }
    // The odometry integrates the IMU through a glitch on the joints (the legs skip the tick).
    if (vio_feed_ && decision.imu_usable) vio_feed_->QueueImu(m.imu);
    return ControllerStatus::kRejected;  // hold the last goals
  }
  data_.camera_fallback = decision.camera_fallback;
  data_.gyro_from_attitude = decision.gyro_from_attitude;
  if (decision.camera_fallback) ++faults_.camera_fallback_ticks;
  if (decision.gyro_from_attitude) ++faults_.gyro_replaced_ticks;
  const std::uint64_t invalid_before = faults_.invalid_pose;
  Timed(ControllerStage::kEstimate, [&] { Estimate(m, dt); });
  Timed(ControllerStage::kAssess, [&] { Assess(); });
  Timed(ControllerStage::kNavigate, [&] { Navigate(); });
  Timed(ControllerStage::kPerceive, [&] { Perceive(); });
  Timed(ControllerStage::kAdapt, [&] { Adapt(); });
  Timed(ControllerStage::kStride, [&] { Stride(dt); });
  Timed(ControllerStage::kProprioceive, [&] { Proprioceive(); });
  Timed(ControllerStage::kIncline, [&] { Incline(); });
  Timed(ControllerStage::kComply, [&] { Comply(dt); });
  Timed(ControllerStage::kSolveLegs, [&] { SolveLegs(); });
  commands_.stamp = m.t;
  const bool degraded = faults_.invalid_pose != invalid_before || decision.camera_fallback ||
                        decision.gyro_from_attitude;
  return degraded ? ControllerStatus::kDegraded : ControllerStatus::kOk;
}

// The safe stop: from the goals of the last good tick straight to the sitting goals over
// controller.sit_time, a short hold, then torque off. Needs no measurement.
void Controller::SafeStop(double t) {
  ++faults_.safe_stop_ticks;
  if (stop_start_ < 0.0) {
    stop_start_ = std::isfinite(t) ? t : data_.t;
    stop_from_ = commands_.q_goal;
    data_.safe_stop = true;
    data_.walking = false;
  }
  const double elapsed = (std::isfinite(t) ? t : data_.t) - stop_start_;
  const double a = std::clamp(elapsed / config_.controller.sit_time, 0.0, 1.0);
  for (std::size_t i = 0; i < commands_.q_goal.size(); ++i) {
    commands_.q_goal[i] = stop_from_[i] + a * (sitting_goals_[i] - stop_from_[i]);
  }
  commands_.safe_stop = true;
  if (elapsed >= config_.controller.sit_time + kSitSettle) {
    commands_.torque_enable.fill(false);
    stopped_ = true;
  }
  if (std::isfinite(t)) {
    commands_.stamp = t;
    data_.t = t;
  }
}

// Estimate: attitude, the per-leg state of (1), the navigation pose.
void Controller::Estimate(const Measurements& m, double dt) {
  data_.t = m.t;
  const RollPitchYaw rpy = ToRollPitchYaw(m.imu.q_WI.toRotationMatrix());
  data_.roll = rpy.roll;
  data_.pitch = rpy.pitch;
  data_.imu_yaw = rpy.yaw;
  // IMU axes are those of B; a gyro the supervisor distrusts is replaced by the attitude's rate.
  data_.omega_B =
      data_.gyro_from_attitude ? supervisor_.decision().omega_from_attitude : m.imu.omega_I;
  estimation::ComputeLegStates(model_, m.joints.q, m.joints.tau, &data_.legs);
  EstimatePose(m, dt);
}

// The pose of the selected odometry. Leg-inertial: the feet in stance by the previous tick's
// flags (the ones they were commanded with) that the foot force of (1) finds loaded, foot tips
// of this tick. VIO: the leg-inertial pose under
// the visual-inertial odometry's correction. VIO beside the truth: the VIO's pose goes to
// data_.beside_truth and the navigation pose is the truth.
void Controller::EstimatePose(const Measurements& m, double dt) {
  const estimation::PoseEstimate external = ExternalPoseOf(m);
  const bool truth = config_.controller.odometry == estimation::OdometrySource::kGroundTruth;
  // The external pose is the navigation pose only when selected: an odometry that has no
  // estimate leaves the pose invalid rather than falling back to the truth.
  data_.pose = truth ? external : estimation::PoseEstimate{};
  if (!truth || config_.controller.vio_beside_truth) {
    if (!odometry_started_) {
      estimation::PoseEstimate start = external;
      if (!start.valid) {
        start = {};
        start.roll = data_.roll;
        start.pitch = data_.pitch;
        start.yaw = data_.imu_yaw;
        start.valid = true;
      }
      start.stamp = m.t;
      SetInitialPose(start);
    }
    estimation::FootReadings feet;
    feet.t = m.t;
    feet.rpy_WB = RollPitchYaw{data_.roll, data_.pitch, data_.imu_yaw};
    // Up in B: the third row of the gravity-aligned frame's rotation from B.
    const Vec3 up_B =
        FromRollPitchYaw(RollPitchYaw{data_.roll, data_.pitch, 0.0}).row(2).transpose();
    const double load_min = config_.controller.stance_load_min;
    double stance_load = 0.0;  // [N] vertical, on the loaded stance feet
    for (LegId leg : kAllLegs) {
      const double load = up_B.dot(data_.legs[leg].F_B);
      const bool loaded = load_min <= 0.0 || load >= load_min;
      data_.contact[leg] = data_.stance[leg] && loaded;
      if (data_.contact[leg]) stance_load += std::max(0.0, load);
      feet.stamp[Idx(leg)] = m.joints.stamp[static_cast<std::size_t>(BusOf(leg))];
      feet.p_BF[Idx(leg)] = data_.legs[leg].p_BF;
      feet.loaded[Idx(leg)] = loaded;
      feet.stance[Idx(leg)] = data_.stance[leg];
    }
    // The odometry steps at the instant all feet are known at (one bus period behind at most).
    estimation::LegInertialMeasurement lm;
    estimation::LegOdometryStatus status = estimation::LegOdometryStatus::kNoSupport;
    const bool aligned = aligned_feet_.Update(feet, &lm);
    if (aligned) status = leg_odometry_.Update(lm);
    if (leg_odometry_.estimate().valid) data_.pose = leg_odometry_.estimate();
    if (vio_feed_) {
      // The share of the robot's weight on the loaded stance feet.
      const double carried = stance_load / weight_;
      EstimateVioPose(m, status == estimation::LegOdometryStatus::kUpdated, carried, dt);
    }
    if (truth) {
      data_.beside_truth = data_.pose;
      data_.pose = external;
    }
  }
  if (!data_.pose.valid) ++faults_.invalid_pose;
}

// VIO: the navigation pose, the odometry's health, and a safe stop when it is lost.
void Controller::EstimateVioPose(const Measurements& m, bool leg_support, double carried,
                                 double dt) {
  data_.pose = vio_feed_->Tick(m, leg_odometry_.estimate(), leg_support, carried, dt);
  const vio::VioHealth health = vio_feed_->health(m.t);
  data_.vio_health = static_cast<std::uint8_t>(health);
  if (health == vio::VioHealth::kBlind) ++faults_.vio_blind_ticks;
  // Beside the truth the VIO's loss is only reported: nothing navigates on it.
  if (health == vio::VioHealth::kLost && !config_.controller.vio_beside_truth) {
    supervisor_.OnOdometryLost(m.t);
  }
}

// Assess: NESM of the measured feet that were commanded to stance, in the gravity-aligned frame
// G of the IMU's roll and pitch, the CoM taken at the body origin (the legs' mass is ignored:
// an approximation). The margin swings with the gait (three feet between tripod switches,
// six at them), so the speed follows the lowest margin of the last step, not the tick's.
void Controller::Assess() {
  const Eigen::Matrix3d R_GB =
      (Eigen::AngleAxisd(data_.pitch, Vec3::UnitY()) * Eigen::AngleAxisd(data_.roll, Vec3::UnitX()))
          .toRotationMatrix();
  PerLeg<Vec3> p_GF{};
  for (LegId leg : kAllLegs) p_GF[leg] = R_GB * data_.legs[leg].p_BF;
  data_.nesm = control::ComputeNesm(p_GF, data_.stance, Vec3::Zero()).nesm;
  // A step ends at a tripod switch; until the first one ends there is no step minimum yet.
  if (walk_start_ >= 0.0 && stride_out_.all_stance_event) {
    if (nesm_step_started_) {
      data_.nesm_step_min = nesm_running_min_;
      nesm_step_known_ = true;
    }
    nesm_running_min_ = data_.nesm;
    nesm_step_started_ = true;
  }
  nesm_running_min_ = std::min(nesm_running_min_, data_.nesm);
  const ControllerConfig& c = config_.controller;
  data_.speed_scale = 1.0;
  if (nesm_step_known_ && c.nesm_slow_below > 0.0 && data_.nesm_step_min < c.nesm_slow_below) {
    data_.speed_scale =
        std::clamp(data_.nesm_step_min / c.nesm_slow_below, c.nesm_min_speed_scale, 1.0);
  }
}

// Navigate: body twist from the path follower (3)-(8), scaled by Assess; stand before startup
// and at the end.
void Controller::Navigate() {
  data_.path = navigation::PathCommand{};
  if (data_.pose.valid) data_.path = follower_.Update(estimation::ToPlanarPose(data_.pose));
  if (data_.speed_scale < 1.0 && !data_.path.finished) {
    data_.path.v_x *= data_.speed_scale;
    data_.path.v_y *= data_.speed_scale;
    data_.path.yaw_rate *= data_.speed_scale;
    ++faults_.nesm_slowdown;
  }
  data_.walking = data_.t >= config_.stand_time() && !data_.path.finished && data_.pose.valid;
}

// Perceive: highest r_e, h_e around the body (sec 4.3.1) and the last proprioceptive r_p, h_p.
void Controller::Perceive() {
  const perception::TerrainQuery query = terrain_map_.QueryMax(data_.pose.p_WB.head<2>());
  data_.terrain_known = query.known;
  data_.terrain.r_e = query.known ? query.r_e : 0.0;
  data_.terrain.h_e = query.known ? query.h_e : 0.0;
  data_.terrain.r_p = proprio_.state().r_p;
  data_.terrain.h_p = proprio_.state().h_p;
}

// Adapt: (19)-(22) in the configured mode.
void Controller::Adapt() {
  data_.adaptation = adaptation::Adapt(
      data_.camera_fallback ? proprio_fallback_ : config_.adaptation, data_.terrain);
}

// Stride: reference foot tips in B (9). Before walking, stand.
void Controller::Stride(double dt) {
  if (data_.walking || walk_start_ >= 0.0) {
    if (walk_start_ < 0.0) walk_start_ = data_.t;
    const gait::BodyTwist cmd =
        data_.walking ? gait::BodyTwist{data_.path.v_x, data_.path.v_y, data_.path.yaw_rate}
                      : gait::BodyTwist{};
    if (stride_.Update(cmd, data_.adaptation.f_stride, data_.adaptation.h_stride, dt,
                       &stride_out_) != gait::StrideStatus::kOk) {
      ++faults_.stride_rejected;
    }
  }
  data_.twist = stride_out_.twist;
  data_.num_stance = stride_out_.num_stance;
  // At the tripod switch (all-stance event, Fig. 6) every foot is nominally down, although
  // the lifting tripod's phase already reads swing at the end of the tick.
  const bool all_down = walk_start_ < 0.0 || stride_out_.all_stance_event;
  for (LegId leg : kAllLegs) {
    data_.stance[leg] = all_down || stride_out_.phase[leg].phase == gait::GaitPhase::kStance;
  }
}

// Proprioceive: foot-tip plane, IMU variance, r_p (14)-(18) and Algorithm 1 on this tick.
void Controller::Proprioceive() {
  perception::ProprioceptiveInput in;
  in.time = data_.t;
  in.roll = data_.roll;
  in.pitch = data_.pitch;
  in.roll_rate = data_.omega_B.x();
  in.pitch_rate = data_.omega_B.y();
  in.c_virt = data_.adaptation.c_virt;
  in.c_max = config_.adaptation.c_virt_max;
  in.all_stance = stride_out_.all_stance_event || walk_start_ < 0.0;
  for (LegId leg : kAllLegs) {
    in.p_BF[leg] = data_.legs[leg].p_BF;
    in.F_BF[leg] = data_.legs[leg].F_B;
    in.stance[leg] = data_.stance[leg];
    data_.F_z[leg] = data_.legs[leg].F_L.z();
  }
  data_.proprio = proprio_.Update(in);
}

// Incline (sec 4.2.3): a new foot-tip plane re-applies the law; the foot orientations come
// from the inclination controller's tables, so no tick searches.
void Controller::Incline() {
  if (!config_.controller.inclination_enabled) return;
  const perception::ProprioceptiveState& pro = data_.proprio;
  if (pro.plane.a != last_plane_a_ || pro.plane.b != last_plane_b_) {
    const control::TerrainInclination terrain =
        pro.inclination_valid ? control::InclinationFromPlane(pro.plane.a, pro.plane.b)
                              : control::TerrainInclination{};
    inclination_->SetTerrain(terrain, model_.config().stance.height);
    last_plane_a_ = pro.plane.a;
    last_plane_b_ = pro.plane.b;
  }
}

// Comply: the stance pattern turned to the reference attitude and shifted against the CoM
// shift, then impedance (10)-(11) along z_L (parallel to z_B).
void Controller::Comply(double dt) {
  const bool incline = config_.controller.inclination_enabled;
  const control::InclinationOutput none;
  const control::InclinationOutput& incl = incline ? inclination_->output() : none;
  data_.body_roll_target = incl.body_roll_ref;
  data_.body_pitch_target = incl.body_pitch_ref;
  data_.com_shift_G = incl.com_shift_G;
  for (LegId leg : kAllLegs) {
    Vec3 p = stride_out_.p_BF_ref[leg];
    p.x() -= incl.com_shift_G.x();
    p.y() -= incl.com_shift_G.y();
    p = incl.R_pattern * p;
    control::ImpedanceController& imp = *impedance_[Idx(leg)];
    imp.SetStiffness(data_.adaptation.c_virt);
    const control::ImpedanceStatus status = imp.Update(data_.F_z[leg], dt);
    if (status == control::ImpedanceStatus::kClamped) ++faults_.impedance_clamped;
    if (status == control::ImpedanceStatus::kInputRejected) ++faults_.impedance_rejected;
    data_.delta_z[leg] = imp.dz();
    p.z() -= imp.dz();  // (11)
    data_.p_BF_cmd[leg] = p;
    data_.foot_orientation[leg] =
        incline ? incl.foot_orientation[leg] : kinematics::FootOrientation{};
  }
}

// The IK at p_LF with the orientation `aligned` if it reaches the target exactly; otherwise
// with the nearest orientation on the straight way from `aligned` to the vertical tarsus (the
// widest reach) that does, found by bisection on the blend s in [0, 1] (1 = aligned). `*s`
// returns the blend used. Deterministic, closed-form IK only: no allocation.
static kinematics::IkResult SolveNearestAligned(const model::LegGeometry& geometry,
                                                const Vec3& p_LF,
                                                const kinematics::FootOrientation& aligned,
                                                double* s) {
  kinematics::IkResult ik = kinematics::SolveLegIk(geometry, p_LF, aligned);
  *s = 1.0;
  if (ik.status == kinematics::IkStatus::kReached) return ik;
  const kinematics::FootOrientation vertical{};
  auto blend = [&](double t) {
    return kinematics::FootOrientation{vertical.delta + t * (aligned.delta - vertical.delta),
                                       vertical.beta + t * (aligned.beta - vertical.beta)};
  };
  kinematics::IkResult best = kinematics::SolveLegIk(geometry, p_LF, vertical);
  *s = 0.0;
  if (best.status != kinematics::IkStatus::kReached) {
    // Not even the vertical tarsus reaches: keep whichever of the two errs less.
    if (best.status == kinematics::IkStatus::kOutOfReach &&
        ik.status != kinematics::IkStatus::kOutOfReach) {
      *s = 1.0;
      return ik;
    }
    return best;
  }
  constexpr int kBisections = 7;  // blend resolution 1/128
  double lo = 0.0;
  double hi = 1.0;
  for (int k = 0; k < kBisections; ++k) {
    const double mid = 0.5 * (lo + hi);
    const kinematics::IkResult trial = kinematics::SolveLegIk(geometry, p_LF, blend(mid));
    if (trial.status == kinematics::IkStatus::kReached) {
      lo = mid;
      best = trial;
    } else {
      hi = mid;
    }
  }
  *s = lo;
  return best;
}

// SolveLegs: IK per leg, position before orientation (SolveNearestAligned). Stance legs' ticks
// that could not take the aligned orientation are counted (issue 12's fallback rate).
void Controller::SolveLegs() {
  const model::LegGeometry& geometry = model_.leg_geometry();
  const bool aligned =
      config_.controller.inclination_enabled &&
      config_.inclination.foot_orientation == control::FootOrientationMode::kAligned;
  for (LegId leg : kAllLegs) {
    const Vec3 p_LF = model_.X_BL(leg).inverse() * data_.p_BF_cmd[leg];
    double s = 1.0;
    const kinematics::IkResult ik =
        aligned ? SolveNearestAligned(geometry, p_LF, data_.foot_orientation[leg], &s)
                : kinematics::SolveLegIk(geometry, p_LF, data_.foot_orientation[leg]);
    data_.alignment[leg] = aligned ? s : 0.0;
    if (aligned && data_.stance[leg]) {
      ++faults_.stance_aligned_ticks;
      if (s < 1.0) ++faults_.orientation_fallback;
    }
    data_.p_LF_cmd[leg] = p_LF;
    data_.ik_status[leg] = ik.status;
    if (ik.status == kinematics::IkStatus::kClamped) ++faults_.ik_clamped;
    if (ik.status == kinematics::IkStatus::kOutOfReach) ++faults_.ik_out_of_reach;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      commands_.q_goal[static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)))] =
          ik.q[j];
    }
  }
}

const perception::ExteroceptiveResult& Controller::ProcessStereoFrame(const StereoFrame& frame) {
  const model::StereoIntrinsics& k = model_.camera_intrinsics();
  ++faults_.stereo_frames;
  if (data_.safe_stop) return last_frame_;
  if (!supervisor_.OnStereoFrame(frame.stamp, data_.t)) {
    ++faults_.stereo_frozen;  // a stuck camera: the same pair again, not entered in the map
    if (vio_feed_) ProcessVioBlindFrame(data_.t);  // the frame's own stamp did not advance
    return last_frame_;
  }
  if (frame.left == nullptr || frame.right == nullptr || frame.width != k.width ||
      frame.height != k.height) {
    ++faults_.stereo_rejected;
    ++faults_.stereo_invalid;
    if (vio_feed_) ProcessVioBlindFrame(data_.t);
    last_frame_ = perception::ExteroceptiveResult{};
    supervisor_.OnStereoResult(false, data_.t);
    return last_frame_;
  }
  if (vio_feed_) ProcessVioFrame(frame);
  const perception::StereoImages images{frame.left, frame.right, frame.channels, frame.bottom_up};
  // Attitude from the IMU, yaw and position from the navigation pose, as of the last tick.
  const RollPitchYaw rpy{data_.roll, data_.pitch, data_.pose.yaw};
  last_frame_ = extero_->Process(images, k, model_.X_BC(), rpy, data_.pose.p_WB, frame.stamp);
  if (last_frame_.valid) {
    terrain_map_.Update(last_frame_.patch, last_frame_.r_e, last_frame_.h_e);
  } else {
    ++faults_.stereo_invalid;
  }
  supervisor_.OnStereoResult(last_frame_.valid, data_.t);
  return last_frame_;
}

const vio::VioCounters* Controller::vio_counters() const {
  return vio_feed_ ? &vio_feed_->counters() : nullptr;
}

// The odometry's frame, with the leg-inertial pose of the tick it was taken at; its counters
// into the fault list.
void Controller::ProcessVioFrame(const StereoFrame& frame) {
  vio_feed_->Frame(frame, leg_odometry_.estimate());
  CopyVioCounters();
}

// A frame period without a usable pair (frozen, wrong size): a blind keyframe, so that the
// window never bridges the gap on the IMU alone (a 10 s freeze so bridged drifted 27 %).
void Controller::ProcessVioBlindFrame(double stamp) {
  vio_feed_->BlindFrame(stamp, leg_odometry_.estimate());
  CopyVioCounters();
}

void Controller::CopyVioCounters() {
  const vio::VioCounters& c = vio_feed_->counters();
  faults_.vio_frames = c.frames;
  faults_.vio_blind_frames = c.blind_frames;
  faults_.vio_tracking_losses = c.tracking_losses;
  faults_.vio_diverged = c.diverged;
  faults_.vio_leg_disagreements = c.leg_disagreements;
  faults_.vio_restarts = c.restarts;
}

}  // namespace weaver::stack
