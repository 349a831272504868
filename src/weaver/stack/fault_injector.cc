#include "weaver/stack/fault_injector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace weaver::stack {

namespace {

// Length of the table of Gaussian pixel noise (walked from a random offset per frame).
constexpr std::size_t kNoiseTable = 1 << 16;

bool TargetsServo(FaultKind k) {
  return k == FaultKind::kBusCorrupt || k == FaultKind::kServoOverload ||
         k == FaultKind::kServoOverheat || k == FaultKind::kNanReading ||
         k == FaultKind::kOutOfRange;
}

bool CameraKind(FaultKind k) {
  return k == FaultKind::kCameraFrozen || k == FaultKind::kCameraNoise;
}

}  // namespace

FaultInjector::FaultInjector(RobotInterface& robot, const std::vector<FaultSpec>& faults, int width,
                             int height, int channels, std::uint64_t seed)
    : robot_(robot), width_(width), height_(height), channels_(channels), rng_(seed) {
  for (const FaultSpec& f : faults) {
    const std::string name = FaultKindName(f.kind);
    if (TargetsServo(f.kind) && (f.target < 0 || f.target >= kNumJoints)) {
      throw std::invalid_argument(name + ": target " + std::to_string(f.target) +
                                  " is not a servo (0-29, JointIndex)");
    }
    if (f.kind == FaultKind::kBusTimeout && (f.target < 0 || f.target >= kNumBuses)) {
      throw std::invalid_argument(name + ": target " + std::to_string(f.target) +
                                  " is not a bus (0-1)");
    }
    if (f.kind == FaultKind::kDeadLeg && (f.target < 1 || f.target > kNumLegs)) {
      throw std::invalid_argument(name + ": target " + std::to_string(f.target) +
                                  " is not a leg (1-6)");
    }
    injections_.push_back(Injection{f});
    if (CameraKind(f.kind)) keeps_frames_ = true;
  }
  if (keeps_frames_) {
    const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                   static_cast<std::size_t>(channels);
    held_left_.resize(n);
    held_right_.resize(n);
    noisy_left_.resize(n);
    noisy_right_.resize(n);
    std::mt19937_64 gen(seed);
    std::normal_distribution<float> normal(0.0F, 1.0F);
    noise_.resize(kNoiseTable);
    for (float& v : noise_) v = normal(gen);
  }
}

bool FaultInjector::Active(FaultKind kind) const {
  for (const Injection& i : injections_) {
    if (i.active && i.spec.kind == kind) return true;
  }
  return false;
}

void FaultInjector::UpdateSchedule(double t) {
  for (Injection& i : injections_) {
    if (i.started_s == kNeverSampled) {
      if (t >= i.spec.at_s && x_ >= i.spec.at_x) {
        i.started_s = t;
        i.active = true;
      }
    } else if (i.active && t - i.started_s >= i.spec.duration_s) {
      i.active = false;
      i.ended_s = t;
    }
  }
}

// A servo whose reply is missing: the controller keeps its last values.
void FaultInjector::HoldServo(std::size_t i, Measurements* m) const {
  if (!delivered_valid_) return;
  m->joints.q[i] = delivered_.joints.q[i];
  m->joints.current[i] = delivered_.joints.current[i];
  m->joints.tau[i] = delivered_.joints.tau[i];
}

RobotStatus FaultInjector::Read(Measurements* m) {
  const RobotStatus status = robot_.Read(m);
  UpdateSchedule(m->t);
  torque_off_.fill(false);
  for (const Injection& inj : injections_) {
    if (inj.active) Apply(inj.spec, m);
  }
  delivered_ = *m;
  delivered_valid_ = true;
  return status;
}

// One active fault on this tick's measurements (the camera faults act in ReadStereo instead).
void FaultInjector::Apply(const FaultSpec& f, Measurements* m) {
  const auto servo = static_cast<std::size_t>(std::clamp(f.target, 0, kNumJoints - 1));
  switch (f.kind) {
    case FaultKind::kImuDropout:
      if (delivered_valid_) m->imu = delivered_.imu;
      break;
    case FaultKind::kImuStaleStamp:
      if (delivered_valid_) m->imu.stamp = delivered_.imu.stamp;
      break;
    case FaultKind::kImuBias:
      m->imu.omega_I.x() += f.magnitude;
      m->imu.omega_I.y() += f.magnitude;
      break;
    case FaultKind::kBusTimeout:
      SilenceBus(f.target, m);
      break;
    case FaultKind::kBusCorrupt:
      HoldServo(servo, m);
      m->joints.flags[servo] |= kServoNoReply;
      break;
    case FaultKind::kServoOverload:
      m->joints.flags[servo] |= kServoOverload | kServoTorqueOff;
      torque_off_[servo] = true;
      break;
    case FaultKind::kServoOverheat:
      m->joints.flags[servo] |= kServoOverheat | kServoTorqueOff;
      torque_off_[servo] = true;
      break;
    case FaultKind::kDeadLeg:
      KillLeg(static_cast<LegId>(std::clamp(f.target, 1, kNumLegs) - 1), m);
      break;
    case FaultKind::kNanReading:
      m->joints.q[servo] = std::numeric_limits<double>::quiet_NaN();
      break;
    case FaultKind::kOutOfRange:
      m->joints.q[servo] = f.magnitude;
      break;
    case FaultKind::kPowerLoss:
      if (delivered_valid_) m->power = delivered_.power;
      break;
    case FaultKind::kCameraBlackout:
    case FaultKind::kCameraFrozen:
    case FaultKind::kCameraNoise:
      break;  // in ReadStereo
  }
}

// A bus that times out: none of its servos replies, and its stamp and reply count stand still.
void FaultInjector::SilenceBus(int bus, Measurements* m) const {
  for (LegId leg : kAllLegs) {
    if (BusOf(leg) != bus) continue;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const auto i = static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)));
      HoldServo(i, m);
      m->joints.flags[i] |= kServoNoReply;
    }
  }
  if (delivered_valid_) {
    const auto b = static_cast<std::size_t>(bus);
    m->joints.stamp[b] = delivered_.joints.stamp[b];
    m->joints.count[b] = delivered_.joints.count[b];
  }
}

// A dead leg: its three servos neither reply nor hold torque.
void FaultInjector::KillLeg(LegId leg, Measurements* m) {
  for (int j = 0; j < kJointsPerLeg; ++j) {
    const auto i = static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)));
    HoldServo(i, m);
    m->joints.flags[i] |= kServoNoReply | kServoTorqueOff;
    torque_off_[i] = true;
  }
}

bool FaultInjector::FitsBuffers(const StereoFrame& f) const {
  return keeps_frames_ && f.left != nullptr && f.right != nullptr && f.width == width_ &&
         f.height == height_ && f.channels == channels_;
}

void FaultInjector::CopyFrame(const StereoFrame& from, std::vector<std::uint8_t>* left,
                              std::vector<std::uint8_t>* right, bool noise, double sigma) {
  const std::size_t n = left->size();
  if (!noise) {
    std::copy(from.left, from.left + n, left->begin());
    std::copy(from.right, from.right + n, right->begin());
    return;
  }
  // A random offset into the table per frame, then cyclic: cheap, and no two frames alike.
  rng_ = rng_ * 6364136223846793005ULL + 1442695040888963407ULL;
  noise_at_ = static_cast<std::size_t>(rng_ >> 33) % noise_.size();
  auto add = [&](const std::uint8_t* src, std::vector<std::uint8_t>* dst) {
    for (std::size_t k = 0; k < n; ++k) {
      const double v = src[k] + sigma * noise_[noise_at_];
      noise_at_ = noise_at_ + 1 == noise_.size() ? 0 : noise_at_ + 1;
      (*dst)[k] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  };
  add(from.left, left);
  add(from.right, right);
}

bool FaultInjector::ReadStereo(StereoFrame* frame) {
  if (!robot_.ReadStereo(frame)) return false;
  if (Active(FaultKind::kCameraBlackout)) return false;
  if (Active(FaultKind::kCameraFrozen) && held_valid_) {
    *frame = held_;  // the stuck driver hands out its last pair again, stamp and all
    return true;
  }
  if (FitsBuffers(*frame)) {
    double sigma = 0.0;
    for (const Injection& i : injections_) {
      if (i.active && i.spec.kind == FaultKind::kCameraNoise) sigma = i.spec.magnitude;
    }
    if (sigma > 0.0) {
      CopyFrame(*frame, &noisy_left_, &noisy_right_, true, sigma);
      frame->left = noisy_left_.data();
      frame->right = noisy_right_.data();
    }
    CopyFrame(*frame, &held_left_, &held_right_, false, 0.0);
    held_ = *frame;
    held_.left = held_left_.data();
    held_.right = held_right_.data();
    held_valid_ = true;
  }
  return true;
}

RobotStatus FaultInjector::Write(const JointCommands& commands) {
  out_ = commands;
  for (std::size_t i = 0; i < out_.torque_enable.size(); ++i) {
    if (torque_off_[i]) out_.torque_enable[i] = false;
  }
  return robot_.Write(out_);
}

}  // namespace weaver::stack
