#include "weaver/sim/simulated_robot.h"

#include <mujoco/mujoco.h>

#include <algorithm>

#include "weaver/sim/mjcf.h"

namespace weaver::sim {

namespace {

// The renderer reports camera poses in the optical convention (x right, y down, z forward);
// the stack's camera frame (model/camera.h) has y up and looks along -z.
const Mat3 kOpticalToCamera = Vec3(1.0, -1.0, -1.0).asDiagonal();

}  // namespace

SimulatedRobot::SimulatedRobot(const model::RobotModel& robot, const SimConfig& config,
                               const Terrain& terrain, std::uint64_t seed, bool cameras)
    : world_(robot, config, terrain, robot.camera(), seed),
      frame_period_(1.0 / robot.camera().rate) {
  if (cameras) {
    renderer_ = StereoRenderer::Create(BuildWorldMjcf(robot, config, terrain, robot.camera(), true),
                                       robot.camera(), &terrain, &camera_error_);
    // The stack sees only the two images; reading back depth would cost time per frame.
    if (renderer_) renderer_->set_left_depth(false);
  }
}

SimulatedRobot::~SimulatedRobot() = default;

void SimulatedRobot::Start(const stack::JointCommands& q_stand) {
  stopped_ = false;
  world_.SetJointGoals(q_stand.q_goal);
}

stack::RobotStatus SimulatedRobot::WaitForTick() {
  if (stopped_) return stack::RobotStatus::kStopped;
  last_step_ = world_.Step();
  return last_step_ == StepStatus::kOk ? stack::RobotStatus::kOk : stack::RobotStatus::kStopped;
}

stack::RobotStatus SimulatedRobot::Read(stack::Measurements* m) {
  const SensorReadings& r = world_.readings();
  m->t = world_.time();
  m->imu.q_WI = r.imu.q_WI;
  m->imu.omega_I = r.imu.omega_WI_I;
  m->imu.f_I = r.imu.f_I;
  m->imu.stamp = r.imu.stamp;
  m->imu.period = r.imu.period;
  m->imu.count = static_cast<std::uint64_t>(r.imu.count);
  m->joints.q = r.joints.q;
  m->joints.current = r.joints.current;
  m->joints.tau = r.joints.torque;
  // The servos' error register as a bus reports it: Overload, and Torque Enable off.
  for (std::size_t i = 0; i < m->joints.flags.size(); ++i) {
    const ServoState& servo = world_.servo_states()[i];
    m->joints.flags[i] =
        static_cast<std::uint8_t>((servo.overloaded ? stack::kServoOverload : 0) |
                                  (servo.torque_enabled ? 0 : stack::kServoTorqueOff));
  }
  for (int bus = 0; bus < stack::kNumBuses; ++bus) {
    const auto b = static_cast<std::size_t>(bus);
    m->joints.stamp[b] = r.joints.stamp[b];
    m->joints.count[b] = static_cast<std::uint64_t>(r.joints.count[b]);
  }
  m->power.voltage = r.power.voltage;
  m->power.current = r.power.current;
  m->power.stamp = r.power.stamp;
  m->power.count = static_cast<std::uint64_t>(r.power.count);
  // The simulator's body pose plays the external pose source (a total station, sec 5.1).
  m->external_pose.p_WB = world_.X_WB().translation();
  m->external_pose.q_WB = world_.q_WB();
  m->external_pose.stamp = m->t;
  m->external_pose.available = true;
  return stopped_ ? stack::RobotStatus::kStopped : stack::RobotStatus::kOk;
}

bool SimulatedRobot::ReadStereo(stack::StereoFrame* frame) {
  if (!renderer_ || stopped_ || world_.time() < next_frame_) return false;
  next_frame_ += frame_period_;
  return RenderStereo(frame);
}

bool SimulatedRobot::RenderStereo(stack::StereoFrame* frame) {
  if (!renderer_) return false;
  const double t = world_.time();
  const mjData* d = world_.data();
  if (!renderer_->Render(d->qpos, world_.model()->nq, t, &frame_)) return false;
  X_WB_at_render_ = world_.X_WB();
  frame->left = frame_.left_rgb.data();
  frame->right = frame_.right_rgb.data();
  frame->width = frame_.width;
  frame->height = frame_.height;
  frame->channels = 3;
  frame->bottom_up = false;
  frame->stamp = t;
  return true;
}

stack::RobotStatus SimulatedRobot::Write(const stack::JointCommands& commands) {
  if (stopped_) return stack::RobotStatus::kStopped;
  world_.SetJointGoals(commands.q_goal);
  // Torque Enable is written when it changes (as a bus driver does), so the servos' own
  // Overload trips are not cleared by the next tick.
  for (std::size_t i = 0; i < commands.torque_enable.size(); ++i) {
    if (commands.torque_enable[i] == torque_enable_[i]) continue;
    torque_enable_[i] = commands.torque_enable[i];
    if (torque_enable_[i]) {
      world_.EnableServoTorque(static_cast<int>(i));
    } else {
      world_.DisableServoTorque(static_cast<int>(i));
    }
  }
  world_.SetFallByTiltOnly(commands.safe_stop);
  return stack::RobotStatus::kOk;
}

void SimulatedRobot::Stop() { stopped_ = true; }

Pose3 SimulatedRobot::rendered_X_BC() const {
  Pose3 X_WC = frame_.X_WC_left;
  X_WC.linear() = X_WC.linear() * kOpticalToCamera;
  return X_WB_at_render_.inverse() * X_WC;
}

}  // namespace weaver::sim
