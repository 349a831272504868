#include "weaver/hardware/dynamixel_robot.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "weaver/common/config.h"
#include "weaver/kinematics/leg_kinematics.h"
#include "weaver/model/robot_model.h"

namespace weaver::hardware {
namespace {

void SleepUntil(double t_steady) {
  std::this_thread::sleep_until(std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(t_steady))));
}

constexpr std::uint8_t kErrorFlags =
    stack::kServoOverload | stack::kServoOverheat | stack::kServoVoltage;

std::string JointName(int joint_index) {
  return std::string(kLegNames[static_cast<std::size_t>(joint_index / kJointsPerLeg)]) + " " +
         kJointNames[static_cast<std::size_t>(joint_index % kJointsPerLeg)];
}

}  // namespace

const char* WatchdogReasonName(WatchdogReason r) {
  switch (r) {
    case WatchdogReason::kNone:
      return "none";
    case WatchdogReason::kStaleJoints:
      return "stale_joint_data";
    case WatchdogReason::kImuLoss:
      return "imu_loss";
    case WatchdogReason::kServoError:
      return "servo_error";
    case WatchdogReason::kStopRequested:
      return "stop_requested";
  }
  return "unknown";
}

DynamixelRobot::DynamixelRobot(RobotDevices devices, HardwareConfig hardware,
                               model::RobotConfig robot, bool dry_run)
    : devices_(std::move(devices)),
      hardware_(std::move(hardware)),
      robot_(std::move(robot)),
      dry_run_(dry_run),
      clock_origin_s_(dynamixel::SteadyNow()) {
  const model::RobotModel model(robot_);
  const auto sit = kinematics::SittingGoals(robot_, hardware_.safety.sit_height);
  if (!sit) {
    throw ConfigError("hardware config",
                      {"safety.sit_height: value '" + std::to_string(hardware_.safety.sit_height) +
                       "' puts the nominal footholds out of the legs' reach"});
  }
  sit_pose_ = *sit;
  for (int i = 0; i < kNumJoints; ++i) {
    limits_[static_cast<std::size_t>(i)] =
        model.leg_geometry().limits[static_cast<std::size_t>(i % kJointsPerLeg)];
  }
}

DynamixelRobot::~DynamixelRobot() { Stop(); }

double DynamixelRobot::now() const { return dynamixel::SteadyNow() - clock_origin_s_; }

void DynamixelRobot::Start(const stack::JointCommands& q_stand) {
  if (started_) throw std::runtime_error("robot: Start called twice");
  const auto protocol =
      hardware_.bus.protocol == 1 ? dynamixel::Protocol::kV1 : dynamixel::Protocol::kV2;
  dynamixel::BusOptions options;
  options.reply_latency_s = hardware_.bus.reply_latency;
  options.retries = hardware_.bus.retries;

  // Buses: one per side, the wiring's IDs with the model of each joint (Table 1).
  std::vector<std::string> problems;
  for (int b = 0; b < stack::kNumBuses; ++b) {
    std::vector<BusServo> servos;
    for (LegId leg : kAllLegs) {
      if (stack::BusOf(leg) != b) continue;
      for (int j = 0; j < kJointsPerLeg; ++j) {
        const auto joint = static_cast<JointId>(j);
        const bool mx106 = model::ServoTypeOf(joint) == model::ServoType::kMx106;
        BusServo s;
        s.id = static_cast<std::uint8_t>(hardware_.wiring[leg].ids[static_cast<std::size_t>(j)]);
        s.joint_index = JointIndex(leg, joint);
        s.model = dynamixel::FindModel(mx106 ? "MX-106" : "MX-64", protocol);
        s.direction = hardware_.wiring[leg].direction[static_cast<std::size_t>(j)];
        s.zero_offset = hardware_.wiring[leg].zero_offset[static_cast<std::size_t>(j)];
        s.k_C = mx106 ? robot_.mx106.k_C() : robot_.mx64.k_C();
        servos.push_back(s);
      }
    }
    auto port =
        dynamixel::OpenSerialPort(devices_.bus[static_cast<std::size_t>(b)], hardware_.bus.baud);
    auto bus = std::make_unique<ServoBus>(std::move(port), protocol, std::move(servos),
                                          hardware_.bus.rate, options, clock_origin_s_);
    for (const std::string& p :
         bus->CheckServos(hardware_.bus.firmware_mx64, hardware_.bus.firmware_mx106)) {
      problems.push_back("bus " + std::to_string(b) + " (" +
                         devices_.bus[static_cast<std::size_t>(b)] + "): " + p);
    }
    buses_[static_cast<std::size_t>(b)] = std::move(bus);
  }
  if (!problems.empty()) {
    std::string text =
        "robot: refusing to move, " + std::to_string(problems.size()) + " servo check(s) failed:";
    for (const std::string& p : problems) text += "\n  " + p;
    throw std::runtime_error(text);
  }
  if (hardware_.bus.firmware_mx64 == 0 || hardware_.bus.firmware_mx106 == 0) {
    std::fprintf(stderr,
                 "robot: warning: servo firmware not checked (bus.firmware_mx64/106 = 0)\n");
  }

  // IMU: the watchdog needs it, so no IMU means no start.
  if (devices_.imu.empty()) throw std::runtime_error("robot: no IMU device given");
  imu_ = std::make_unique<Imu3dmGx3>(devices_.imu, hardware_.imu_baud, clock_origin_s_);
  const double imu_deadline = dynamixel::SteadyNow() + 1.0;
  stack::ImuSample imu;
  while (imu.count == 0 && dynamixel::SteadyNow() < imu_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    imu_->Latest(&imu);
  }
  if (imu.count == 0) {
    throw std::runtime_error("robot: IMU '" + devices_.imu + "': no 0xC8 packet within 1 s");
  }
  if (!devices_.left_camera.empty()) {
    cameras_ = std::make_unique<StereoCamera>(devices_.left_camera, devices_.right_camera,
                                              clock_origin_s_);
  }

  // Torque on at the present pose, then a linear ramp to the (clamped) standing pose.
  std::array<double, kNumJoints> q_present{};
  for (auto& bus : buses_) {
    if (!bus->ReadPositions(&q_present)) {
      throw std::runtime_error("robot: cannot read the present pose of every servo");
    }
  }
  last_goal_ = q_present;
  std::array<double, kNumJoints> target{};
  for (std::size_t i = 0; i < target.size(); ++i) {
    target[i] = std::clamp(q_stand.q_goal[i], limits_[i].min, limits_[i].max);
  }
  started_ = true;
  if (!dry_run_) {
    for (auto& bus : buses_) bus->SendGoalsNow(q_present);
    for (auto& bus : buses_) {
      if (!bus->SetTorque(true)) {
        SitDownAndTorqueOff();
        throw std::runtime_error("robot: a servo did not confirm torque on; torque is off");
      }
    }
    RampTo(target, hardware_.safety.ramp_time);
  }
  for (auto& bus : buses_) {
    bus->SetWriteGoals(!dry_run_);
    bus->SetGoals(dry_run_ ? q_present : target);
    bus->Start();
  }
  // The controller's first tick must see data from every servo: wait for one complete cycle
  // of each bus (a servo that never answers fails the start, torque goes off).
  const double cycle_deadline = dynamixel::SteadyNow() + 2.0 + 10.0 * hardware_.bus.reply_latency;
  for (int b = 0; b < stack::kNumBuses; ++b) {
    stack::JointSample joints;
    for (;;) {
      buses_[static_cast<std::size_t>(b)]->Snapshot(b, &joints);
      if (joints.stamp[static_cast<std::size_t>(b)] != stack::kNeverSampled) break;
      if (dynamixel::SteadyNow() > cycle_deadline) {
        SitDownAndTorqueOff();
        stopped_ = true;
        throw std::runtime_error("robot: bus " + std::to_string(b) +
                                 ": no complete read cycle of every servo within the start-up "
                                 "time; torque is off");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  next_tick_s_ = dynamixel::SteadyNow();
}

void DynamixelRobot::RampTo(const std::array<double, kNumJoints>& q_target, double duration_s) {
  const std::array<double, kNumJoints> q_from = last_goal_;
  const double period = 1.0 / hardware_.bus.rate;
  const int steps = std::max(1, static_cast<int>(duration_s / period));
  double next = dynamixel::SteadyNow();
  std::array<double, kNumJoints> q{};
  for (int k = 1; k <= steps; ++k) {
    const double a = static_cast<double>(k) / steps;
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = q_from[i] + a * (q_target[i] - q_from[i]);
    for (auto& bus : buses_) bus->SendGoalsNow(q);
    next += period;
    SleepUntil(next);
  }
  last_goal_ = q_target;
}

std::array<double, kNumJoints> DynamixelRobot::PresentPose() const {
  // Servos that do not answer keep their last goal.
  std::array<double, kNumJoints> q = last_goal_;
  for (const auto& bus : buses_) {
    if (bus) bus->ReadPositions(&q);
  }
  return q;
}

void DynamixelRobot::SitDownAndTorqueOff() {
  for (auto& bus : buses_) {
    if (bus) bus->StopThread();
  }
  if (dry_run_) {
    diag_.torque_off_confirmed = true;
    return;
  }
  last_goal_ = PresentPose();
  RampTo(sit_pose_, hardware_.safety.sit_time);
  bool off = true;
  for (auto& bus : buses_) {
    if (bus && !bus->SetTorque(false)) off = false;
  }
  diag_.torque_off_confirmed = off;
}

void DynamixelRobot::Trip(WatchdogReason reason, int bus, int joint, std::uint8_t flags,
                          double age_s) {
  if (diag_.watchdog == WatchdogReason::kNone) {
    diag_.watchdog = reason;
    trip_bus_ = bus;
    trip_joint_ = joint;
    trip_flags_ = flags;
    trip_age_s_ = age_s;
  }
  SitDownAndTorqueOff();
  stopped_ = true;
}

stack::RobotStatus DynamixelRobot::WaitForTick() {
  if (!started_ || stopped_) return stack::RobotStatus::kStopped;
  const double period = control_period();
  next_tick_s_ += period;
  const double t_steady = dynamixel::SteadyNow();
  if (t_steady > next_tick_s_) {
    ++diag_.tick_overruns;
    next_tick_s_ = t_steady;
  } else {
    SleepUntil(next_tick_s_);
  }
  ++diag_.ticks;

  // Watchdog: a stop request, stale joints, a silent IMU, a servo error.
  const double t = now();
  if (stop_requested_) {
    Trip(WatchdogReason::kStopRequested, -1, -1, 0, 0.0);
    return stack::RobotStatus::kStopped;
  }
  stack::JointSample joints;
  for (int b = 0; b < stack::kNumBuses; ++b) {
    buses_[static_cast<std::size_t>(b)]->Snapshot(b, &joints);
    const double age = t - joints.stamp[static_cast<std::size_t>(b)];
    if (age > hardware_.safety.stale_timeout) {
      Trip(WatchdogReason::kStaleJoints, b, -1, 0, age);
      return stack::RobotStatus::kStopped;
    }
  }
  stack::ImuSample imu;
  imu_->Latest(&imu);
  if (t - imu.stamp > hardware_.safety.imu_timeout) {
    Trip(WatchdogReason::kImuLoss, -1, -1, 0, t - imu.stamp);
    return stack::RobotStatus::kStopped;
  }
  if (hardware_.safety.stop_on_servo_error) {
    for (std::size_t i = 0; i < joints.flags.size(); ++i) {
      if (joints.flags[i] & kErrorFlags) {
        Trip(WatchdogReason::kServoError, stack::BusOf(static_cast<LegId>(i / kJointsPerLeg)),
             static_cast<int>(i), joints.flags[i], 0.0);
        return stack::RobotStatus::kStopped;
      }
    }
  }
  return stack::RobotStatus::kOk;
}

stack::RobotStatus DynamixelRobot::Read(stack::Measurements* m) {
  if (!started_) return stack::RobotStatus::kStopped;
  m->t = now();
  for (int b = 0; b < stack::kNumBuses; ++b) {
    buses_[static_cast<std::size_t>(b)]->Snapshot(b, &m->joints);
  }
  imu_->Latest(&m->imu);
  // No battery sensor driver: power stays "never sampled" (count 0); summary.json says so. (The
  // servos' own voltage x current is no substitute: the supply draws about PWM duty x current.)
  m->external_pose.available = false;
  if (stopped_) return stack::RobotStatus::kStopped;
  bool stale = false;
  for (std::uint8_t f : m->joints.flags) {
    if (f & kErrorFlags) return stack::RobotStatus::kFault;
    if (f & stack::kServoNoReply) stale = true;
  }
  const double bus_period = 1.0 / hardware_.bus.rate;
  for (double s : m->joints.stamp) stale = stale || (m->t - s > 1.5 * bus_period);
  stale = stale || (m->t - m->imu.stamp > 3.0 * control_period());
  return stale ? stack::RobotStatus::kStale : stack::RobotStatus::kOk;
}

bool DynamixelRobot::ReadStereo(stack::StereoFrame* frame) {
  return cameras_ != nullptr && cameras_->Latest(frame);
}

stack::RobotStatus DynamixelRobot::Write(const stack::JointCommands& commands) {
  if (!started_ || stopped_) return stack::RobotStatus::kStopped;
  // Limits below the controller: whatever it asks, no goal leaves the joint range.
  std::array<double, kNumJoints> q{};
  for (std::size_t i = 0; i < q.size(); ++i) {
    // A servo switched off keeps its last goal (it is limp; the goal matters once re-enabled).
    const double want = commands.torque_enable[i] ? commands.q_goal[i] : last_goal_[i];
    q[i] = std::clamp(want, limits_[i].min, limits_[i].max);
    if (q[i] != want) ++diag_.limit_clamps;
  }
  last_goal_ = q;
  if (!dry_run_) {
    for (auto& bus : buses_) {
      bus->SetGoals(q);
      bus->SetTorqueEnable(commands.torque_enable);
    }
  }
  return stack::RobotStatus::kOk;
}

void DynamixelRobot::Stop() {
  if (stopped_) return;
  stopped_ = true;
  if (!started_) return;
  try {
    if (diag_.watchdog == WatchdogReason::kNone) diag_.watchdog = WatchdogReason::kStopRequested;
    SitDownAndTorqueOff();
  } catch (...) {
    // Stop never throws; what failed is visible as torque_off_confirmed = false.
    diag_.torque_off_confirmed = false;
  }
}

RobotDiagnostics DynamixelRobot::diagnostics() const {
  RobotDiagnostics d = diag_;
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    if (!buses_[b]) continue;
    d.bus_timing[b] = buses_[b]->timing();
    d.bus_stats[b] = buses_[b]->stats();
  }
  if (imu_) d.imu = imu_->stats();
  switch (d.watchdog) {
    case WatchdogReason::kStaleJoints:
      d.watchdog_detail = "bus " + std::to_string(trip_bus_) + ": joint data " +
                          std::to_string(static_cast<int>(trip_age_s_ * 1000.0)) + " ms old";
      break;
    case WatchdogReason::kImuLoss:
      d.watchdog_detail =
          "IMU data " + std::to_string(static_cast<int>(trip_age_s_ * 1000.0)) + " ms old";
      break;
    case WatchdogReason::kServoError: {
      std::string what;
      if (trip_flags_ & stack::kServoOverload) what += " overload";
      if (trip_flags_ & stack::kServoOverheat) what += " overheating";
      if (trip_flags_ & stack::kServoVoltage) what += " input_voltage";
      const auto leg = static_cast<LegId>(trip_joint_ / kJointsPerLeg);
      const int id =
          hardware_.wiring[leg].ids[static_cast<std::size_t>(trip_joint_ % kJointsPerLeg)];
      d.watchdog_detail = "ID " + std::to_string(id) + " (" + JointName(trip_joint_) + "):" + what;
      break;
    }
    default:
      break;
  }
  return d;
}

}  // namespace weaver::hardware
