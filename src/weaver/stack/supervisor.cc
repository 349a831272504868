#include "weaver/stack/supervisor.h"

#include <cmath>

namespace weaver::stack {

namespace {

// Full scale of the 3DM-GX3-25's gyro (LORD MicroStrain datasheet): +-300 deg/s. A healthy
// sensor saturates there, so a rate beyond it is a fault. The accelerometer is not checked:
// the controller does not read it. (The simulated one does reach its 5 g in foot impacts on
// rough ground, testbed C; the odometry knows: vio.estimator.accel_range.)
constexpr double kGyroRange = 300.0 * M_PI / 180.0;  // [rad/s]

constexpr std::uint8_t kErrorFlags = kServoOverload | kServoOverheat | kServoVoltage;

}  // namespace

Supervisor::Supervisor(const ControllerConfig& config, const model::RobotModel& model,
                       bool uses_camera)
    : config_(config), uses_camera_(uses_camera) {
  for (int i = 0; i < kNumJoints; ++i) {
    limits_[static_cast<std::size_t>(i)] =
        model.leg_geometry().limits[static_cast<std::size_t>(i % kJointsPerLeg)];
  }
}

void Supervisor::Set(Detection d, bool active, int where, Response r, double t) {
  bool& was = active_[static_cast<std::size_t>(d)];
  if (active && !was) {
    if (num_events_ < kMaxFaultEvents) {
      events_[static_cast<std::size_t>(num_events_++)] = FaultEvent{d, r, t, where};
    } else {
      ++events_dropped_;
    }
  }
  was = active;
}

void Supervisor::Stop(Detection d, double t) {
  if (decision_.safe_stop) return;
  decision_.safe_stop = true;
  stop_reason_ = d;
  stop_time_ = t;
}

// IMU: lost (no sample), stale stamps (samples without a new stamp), gyro against attitude.
void Supervisor::CheckImu(const Measurements& m) {
  const ImuSample& imu = m.imu;
  const double age = m.t - imu.stamp;  // +inf before the first sample
  const bool fresh = age <= config_.stale_timeout;
  if (fresh) imu_fresh_count_ = imu.count;
  const bool lost = !fresh && imu.count == imu_fresh_count_;
  const bool stale_stamp = !fresh && imu.count != imu_fresh_count_;
  Set(Detection::kImuLost, lost, -1, Response::kSafeStop, m.t);
  Set(Detection::kImuStaleStamp, stale_stamp, -1, Response::kSafeStop, m.t);
  if (lost) Stop(Detection::kImuLost, m.t);
  if (stale_stamp) Stop(Detection::kImuStaleStamp, m.t);
  // The body rate from two successive on-board attitudes, against the gyro, low-passed.
  if (fresh && imu.stamp > imu_prev_stamp_ && std::isfinite(imu_prev_stamp_)) {
    const double h = imu.stamp - imu_prev_stamp_;
    const Eigen::AngleAxisd step(imu_prev_q_.conjugate() * imu.q_WI);
    decision_.omega_from_attitude = step.axis() * step.angle() / h;
    const double a = std::min(1.0, h / config_.gyro_bias_window);
    gyro_residual_ += a * ((imu.omega_I - decision_.omega_from_attitude) - gyro_residual_);
  }
  if (fresh && imu.stamp != imu_prev_stamp_) {
    imu_prev_stamp_ = imu.stamp;
    imu_prev_q_ = imu.q_WI;
  }
  const bool inconsistent = gyro_residual_.head<2>().norm() > config_.gyro_bias_limit;
  Set(Detection::kImuInconsistent, inconsistent, -1, Response::kGyroFromAttitude, m.t);
  decision_.gyro_from_attitude = inconsistent;
}

// Buses and servos: missing replies ride through, a lost bus or a servo error stops.
void Supervisor::CheckJoints(const Measurements& m) {
  const JointSample& j = m.joints;
  for (int b = 0; b < kNumBuses; ++b) {
    const bool lost = m.t - j.stamp[static_cast<std::size_t>(b)] > config_.stale_timeout;
    Set(Detection::kBusLost, lost, b, Response::kSafeStop, m.t);
    if (lost) Stop(Detection::kBusLost, m.t);
  }
  bool no_reply = false;
  int no_reply_at = -1;
  bool error = false;
  int error_at = -1;
  for (int i = 0; i < kNumJoints; ++i) {
    const std::uint8_t f = j.flags[static_cast<std::size_t>(i)];
    if ((f & kServoNoReply) == 0) no_reply_since_[static_cast<std::size_t>(i)] = m.t;
    if ((f & kServoNoReply) != 0 && !no_reply) {
      no_reply = true;
      no_reply_at = i;
    }
    if ((f & (kErrorFlags | kServoTorqueOff)) != 0 && !error) {
      error = true;
      error_at = i;
    }
  }
  Set(Detection::kBusNoReply, no_reply, no_reply_at, Response::kRideThrough, m.t);
  const Response on_error = config_.stop_on_servo_error ? Response::kSafeStop : Response::kNone;
  Set(Detection::kServoError, error, error_at, on_error, m.t);
  bool dead = false;
  int dead_leg = -1;
  for (LegId leg : kAllLegs) {
    int gone = 0;
    for (int k = 0; k < kJointsPerLeg; ++k) {
      const std::uint8_t f =
          j.flags[static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(k)))];
      const auto i = static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(k)));
      // Gone: no torque, or no reply for longer than a bus may lag (not one missed cycle).
      const bool long_silent =
          (f & kServoNoReply) != 0 && m.t - no_reply_since_[i] > config_.stale_timeout;
      if ((f & kServoTorqueOff) != 0 || long_silent) ++gone;
    }
    if (gone == kJointsPerLeg && !dead) {
      dead = true;
      dead_leg = PaperNumber(leg);
    }
  }
  Set(Detection::kLegDead, dead, dead_leg, on_error, m.t);
  if (config_.stop_on_servo_error && dead) Stop(Detection::kLegDead, m.t);
  if (config_.stop_on_servo_error && error) Stop(Detection::kServoError, m.t);
}

// NaN or out-of-range readings: the tick is rejected; for longer than stale_timeout, stop.
bool Supervisor::ReadingsUsable(const Measurements& m) {
  const ImuSample& imu = m.imu;
  bool finite = std::isfinite(m.t) && imu.q_WI.coeffs().allFinite() && imu.omega_I.allFinite();
  bool in_range = imu.omega_I.cwiseAbs().maxCoeff() <= kGyroRange;
  decision_.imu_usable = finite && in_range && imu.f_I.allFinite();
  int where = -1;
  for (int i = 0; i < kNumJoints; ++i) {
    const double q = m.joints.q[static_cast<std::size_t>(i)];
    const double tau = m.joints.tau[static_cast<std::size_t>(i)];
    if (!std::isfinite(q) || !std::isfinite(tau)) {
      if (finite) where = i;
      finite = false;
      continue;
    }
    const model::JointLimit& lim = limits_[static_cast<std::size_t>(i)];
    if (q < lim.min - config_.out_of_range_margin || q > lim.max + config_.out_of_range_margin) {
      if (in_range && finite) where = i;
      in_range = false;
    }
  }
  Set(Detection::kNanReading, !finite, where, Response::kHoldGoals, m.t);
  Set(Detection::kOutOfRange, finite && !in_range, where, Response::kHoldGoals, m.t);
  const bool usable = finite && in_range;
  decision_.out_of_range = finite && !in_range;
  if (usable) {
    unusable_since_ = -1.0;
  } else if (std::isfinite(m.t)) {
    if (unusable_since_ < 0.0) unusable_since_ = m.t;
    if (m.t - unusable_since_ > config_.stale_timeout) {
      Stop(finite ? Detection::kOutOfRange : Detection::kNanReading, m.t);
    }
  }
  return usable;
}

void Supervisor::OnOdometryLost(double t) {
  Set(Detection::kOdometryLost, true, -1, Response::kSafeStop, t);
  Stop(Detection::kOdometryLost, t);
}

void Supervisor::CheckCamera(double t) {
  const bool lost = uses_camera_ && t - last_valid_frame_t_ > config_.camera_timeout;
  Set(Detection::kCameraLost, lost, -1, Response::kProprioceptive, t);
  decision_.camera_fallback = lost;
}

const SupervisorDecision& Supervisor::Update(const Measurements& m) {
  if (decision_.safe_stop) return decision_;
  decision_.reject_tick = !ReadingsUsable(m);
  if (!decision_.reject_tick) {
    CheckImu(m);
    CheckJoints(m);
    CheckCamera(m.t);
  }
  const bool power_lost =
      m.t - m.power.stamp > config_.power_timeout && m.power.stamp != kNeverSampled;
  Set(Detection::kPowerLost, power_lost, -1, Response::kNone, m.t);
  return decision_;
}

bool Supervisor::OnStereoFrame(double stamp, double t) {
  const bool frozen = last_frame_stamp_ != kNeverSampled && !(stamp > last_frame_stamp_);
  Set(Detection::kCameraFrozen, frozen, -1, Response::kDiscardFrame, t);
  if (!frozen) last_frame_stamp_ = stamp;
  return !frozen;
}

void Supervisor::OnStereoResult(bool valid, double t) {
  Set(Detection::kStereoInvalid, !valid, -1, Response::kDiscardFrame, t);
  if (valid) last_valid_frame_t_ = t;
}

}  // namespace weaver::stack
