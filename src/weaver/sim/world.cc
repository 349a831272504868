#include "weaver/sim/world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "weaver/kinematics/leg_kinematics.h"
#include "weaver/sim/grass.h"
#include "weaver/sim/hfield.h"
#include "weaver/sim/mjcf.h"

namespace weaver::sim {
namespace {

// Longest failure message kept (reserved up front so a failure does not allocate).
constexpr std::size_t kFailureCapacity = 512;

// MuJoCo reports warnings through one process-wide hook; each thread keeps its last text so
// that parallel worlds do not mix their messages and nothing is printed.
thread_local char g_last_warning[256] = "";
void RecordWarning(const char* message) {
  std::snprintf(g_last_warning, sizeof(g_last_warning), "%s", message);
}

const char* WarningName(int k) {
  static constexpr std::array<const char*, 8> kNames = {"INERTIA",   "CONTACTFULL", "CNSTRFULL",
                                                        "VGEOMFULL", "BADQPOS",     "BADQVEL",
                                                        "BADQACC",   "BADCTRL"};
  return k >= 0 && k < static_cast<int>(kNames.size()) ? kNames[static_cast<std::size_t>(k)]
                                                       : "UNKNOWN";
}

int IdOf(const mjModel* m, int type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("World: generated model lacks '" + name + "'");
  return id;
}

}  // namespace

World::World(const model::RobotModel& robot, const SimConfig& config, const Terrain& terrain,
             const CameraConfig& camera, std::uint64_t seed)
    : robot_(robot), config_(config), terrain_(terrain), sensors_(robot, config.sensors, seed) {
  mju_user_warning = RecordWarning;
  failure_.reserve(kFailureCapacity);
  control_period_ = 1.0 / config.physics.control_rate;
  substeps_ = std::max(1, static_cast<int>(std::lround(control_period_ / config.physics.timestep)));

  std::string error;
  m_ = LoadMjcfString(BuildWorldMjcf(robot, config, terrain, camera, false), &error);
  if (m_ == nullptr) throw std::runtime_error("World: MuJoCo rejected the model: " + error);
  d_ = mj_makeData(m_);
  FillHeightfield(terrain_, m_, IdOf(m_, mjOBJ_HFIELD, kTerrainHfieldName));
  LookUpIds();
  // The robot's mass: the torso's subtree (loose stones are bodies of their own).
  const int torso = IdOf(m_, mjOBJ_BODY, kTorsoBodyName);
  for (int b = 0; b < m_->nbody; ++b) {
    if (m_->body_rootid[b] == torso) mass_ += m_->body_mass[b];
  }
  stone_sleep_ = std::make_unique<StoneSleep>(m_, torso, config.physics.stone_sleep);
  PlaceStanding();
}

World::~World() {
  if (d_ != nullptr) mj_deleteData(d_);
  if (m_ != nullptr) mj_deleteModel(m_);
}

void World::LookUpIds() {
  for (LegId leg : kAllLegs) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const auto joint = static_cast<JointId>(j);
      const auto i = static_cast<std::size_t>(JointIndex(leg, joint));
      const std::string name = JointName(leg, joint);
      const int jid = IdOf(m_, mjOBJ_JOINT, name);
      qpos_adr_[i] = m_->jnt_qposadr[jid];
      dof_adr_[i] = m_->jnt_dofadr[jid];
      actuator_[i] = IdOf(m_, mjOBJ_ACTUATOR, name);
      link_body_[i] = IdOf(m_, mjOBJ_BODY, name);
      servo_[i] = MakeServoParams(robot_.servo(joint), config_.power.servo_bus_voltage,
                                  config_.sensors.joints.counts_per_rev);
      limits_[i] = robot_.leg_geometry().limits[static_cast<std::size_t>(j)];
    }
    foot_geom_[leg] = IdOf(m_, mjOBJ_GEOM, FootGeomName(leg));
  }
  torso_ = IdOf(m_, mjOBJ_BODY, kTorsoBodyName);
  const int root = IdOf(m_, mjOBJ_JOINT, kRootJointName);
  root_qpos_ = m_->jnt_qposadr[root];
  root_dof_ = m_->jnt_dofadr[root];
  gyro_adr_ = m_->sensor_adr[IdOf(m_, mjOBJ_SENSOR, kImuGyroName)];
  accel_adr_ = m_->sensor_adr[IdOf(m_, mjOBJ_SENSOR, kImuAccelName)];
  quat_adr_ = m_->sensor_adr[IdOf(m_, mjOBJ_SENSOR, kImuQuatName)];
}

void World::PlaceStanding() {
  for (LegId leg : kAllLegs) {
    const Vec5 q = kinematics::StanceJointAngles(robot_, leg);
    for (int j = 0; j < kJointsPerLeg; ++j) {
      standing_pose_[static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)))] = q[j];
    }
  }
  // Lift the body so that no foot starts inside the ground, whatever the relief.
  const PhysicsConfig& p = config_.physics;
  const Mat3 R_WB = Eigen::AngleAxisd(p.start_yaw, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 p_WB0(p.start_xy[0], p.start_xy[1], 0.0);
  double ground = terrain_.hfield.HeightAt(p_WB0.x(), p_WB0.y());
  for (LegId leg : kAllLegs) {
    const Vec3 p_WF = p_WB0 + R_WB * robot_.p_BF_stance(leg);
    ground = std::max(ground, terrain_.hfield.HeightAt(p_WF.x(), p_WF.y()));
  }
  Pose3 X_WB = Pose3::Identity();
  X_WB.linear() = R_WB;
  X_WB.translation() = Vec3(
      p_WB0.x(), p_WB0.y(),
      ground + robot_.config().stance.height + robot_.config().leg.foot_radius + p.start_clearance);
  for (std::size_t i = 0; i < kNumJoints; ++i) d_->qpos[qpos_adr_[i]] = standing_pose_[i];
  // The servos start holding the standing pose; later goals travel over the buses.
  SetJointGoals(standing_pose_);
  goals_ = pending_goals_;
  SetBodyPose(X_WB);
}

void World::SetBodyPose(const Pose3& X_WB) {
  const Eigen::Quaterniond q(X_WB.linear());
  double* qpos = d_->qpos + root_qpos_;
  qpos[0] = X_WB.translation().x();
  qpos[1] = X_WB.translation().y();
  qpos[2] = X_WB.translation().z();
  qpos[3] = q.w();
  qpos[4] = q.x();
  qpos[5] = q.y();
  qpos[6] = q.z();
  mju_zero(d_->qvel, m_->nv);
  mju_zero(d_->qacc_warmstart, m_->nv);
  mj_forward(m_, d_);
  SampleSensors();
}

void World::SetJointGoals(const std::array<double, kNumJoints>& q_goal) {
  const int counts = config_.sensors.joints.counts_per_rev;
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    const double q = std::isfinite(q_goal[i]) ? q_goal[i] : pending_goals_[i];
    pending_goals_[i] = QuantiseAngle(std::clamp(q, limits_[i].min, limits_[i].max), counts);
  }
}

void World::EnableServoTorque(int i) {
  if (i >= 0 && i < kNumJoints) EnableTorque(servo_state_[static_cast<std::size_t>(i)]);
}

void World::DisableServoTorque(int i) {
  if (i >= 0 && i < kNumJoints) servo_state_[static_cast<std::size_t>(i)].torque_enabled = false;
}

void World::UpdateServoBus() {
  // Slack for comparing times built from whole physics steps [s].
  constexpr double kSlack = 1e-9;
  const double t = d_->time;
  const double period = 1.0 / config_.sensors.joints.rate;
  for (std::size_t b = 0; b < 2; ++b) {
    const double offset = 0.5 * period * static_cast<double>(b);
    // A bus cycle sends the latest goals of its legs (sync write) ...
    if (t + kSlack >= offset + static_cast<double>(bus_next_[b]) * period) {
      while (offset + static_cast<double>(bus_next_[b]) * period <= t + kSlack) ++bus_next_[b];
      for (LegId leg : kAllLegs) {
        if (static_cast<std::size_t>(BusOf(leg)) != b) continue;
        for (int j = 0; j < kJointsPerLeg; ++j) {
          const auto i = static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)));
          in_flight_[i] = pending_goals_[i];
        }
      }
      bus_in_flight_[b] = true;
      bus_apply_at_[b] = t + config_.sensors.joints.goal_latency;
    }
    // ... which the servos apply once the packet has arrived.
    if (bus_in_flight_[b] && t + kSlack >= bus_apply_at_[b]) {
      for (LegId leg : kAllLegs) {
        if (static_cast<std::size_t>(BusOf(leg)) != b) continue;
        for (int j = 0; j < kJointsPerLeg; ++j) {
          const auto i = static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)));
          goals_[i] = in_flight_[i];
        }
      }
      bus_in_flight_[b] = false;
    }
  }
}

void World::ApplyServos(ServoBusPower& bus) {
  bus = ServoBusPower{};
  const double dt = m_->opt.timestep;
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    const ServoOutput out = StepServo(servo_[i], goals_[i], d_->qpos[qpos_adr_[i]],
                                      d_->qvel[dof_adr_[i]], dt, servo_state_[i]);
    d_->ctrl[actuator_[i]] = out.torque;
    servo_out_[i] = out;
    bus.Add(out);
  }
}

void World::ApplyGrass() {
  if (terrain_.grass.empty()) return;
  // Points sampled along each link for its depth in the sward.
  constexpr int kSamples = 4;
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    const int b = link_body_[i];
    double* f = d_->xfrc_applied + 6 * b;
    mju_zero(f, 6);
    const double* p = d_->xipos + 3 * b;
    const GrassPatch* grass = terrain_.GrassAt(p[0]);
    if (grass == nullptr) {
      grass_engaged_[i] = false;
      continue;
    }
    // The link runs from its joint to the next joint (the foot for the tarsus).
    const int joint_index = static_cast<int>(i);
    const bool tarsus = joint_index % kJointsPerLeg == kJointsPerLeg - 1;
    const double* a = d_->xpos + 3 * b;
    const double* e =
        tarsus ? d_->geom_xpos + 3 * foot_geom_[static_cast<LegId>(joint_index / kJointsPerLeg)]
               : d_->xpos + 3 * link_body_[i + 1];
    const Vec3 p0(a[0], a[1], a[2]);
    const Vec3 p1(e[0], e[1], e[2]);
    const double length = (p1 - p0).norm();
    // Elastic stems (file comment of grass.h): stiffness and slip force of the stems the link
    // touches, summed over its submerged samples.
    double stiffness = 0.0;
    double slip_force = 0.0;
    for (int k = 0; k < kSamples; ++k) {
      const Vec3 q = p0 + (p1 - p0) * ((k + 0.5) / kSamples);
      const StemResistance r = StemResistanceAt(
          *grass, q.z() - terrain_.hfield.HeightAt(q.x(), q.y()), length / kSamples);
      stiffness += r.stiffness;
      slip_force += r.slip_force;
    }
    const Vec2 p_xy(p[0], p[1]);
    if (stiffness <= 0.0) {
      grass_engaged_[i] = false;
    } else {
      if (!grass_engaged_[i]) {
        grass_anchor_[i] = p_xy;
        grass_engaged_[i] = true;
      }
      // Stems bend up to the slip deflection, then slide off and the next ones engage.
      const double slip = slip_force / stiffness;
      Vec2 deflection = p_xy - grass_anchor_[i];
      const double norm = deflection.norm();
      if (norm > slip) {
        deflection *= slip / norm;
        grass_anchor_[i] = p_xy - deflection;
      }
      f[0] = -stiffness * deflection.x();
      f[1] = -stiffness * deflection.y();
    }
    if (p[2] > terrain_.hfield.HeightAt(p[0], p[1]) + grass->height) continue;
    // Viscous drag on the link's centre of mass: -drag * v (rotational part left zero).
    double v[6];
    mj_objectVelocity(m_, d_, mjOBJ_BODY, b, v, 0);
    f[0] -= grass->drag * v[3];
    f[1] -= grass->drag * v[4];
    f[2] -= grass->drag * v[5];
  }
}

void World::UpdateFootFriction() {
  if (terrain_.segments.empty()) return;
  // One hfield geom cannot carry per-segment friction; the foot under each segment takes it.
  for (LegId leg : kAllLegs) {
    const int g = foot_geom_[leg];
    const int s = terrain_.SegmentAt(d_->geom_xpos[3 * g]);
    m_->geom_friction[3 * g] = s >= 0 ? terrain_.segments[static_cast<std::size_t>(s)].friction
                                      : config_.physics.foot_friction;
  }
}

bool World::CheckHealth() {
  for (int k = 0; k < mjNWARNING; ++k) {
    if (d_->warning[k].number > 0) {
      char buf[kFailureCapacity];
      std::snprintf(buf, sizeof(buf), "MuJoCo warning %s at t = %.3f s: %s", WarningName(k),
                    d_->time, g_last_warning);
      failure_ = buf;
      return false;
    }
  }
  for (int i = 0; i < m_->nq; ++i) {
    if (!std::isfinite(d_->qpos[i])) {
      failure_ = "non-finite state";
      return false;
    }
  }
  return true;
}

void World::SampleSensors() {
  SensorTruth& t = truth_;
  t.time = d_->time;
  const double* sq = d_->sensordata + quat_adr_;
  t.q_WI = Eigen::Quaterniond(sq[0], sq[1], sq[2], sq[3]);
  t.omega_WI_I =
      Vec3(d_->sensordata[gyro_adr_], d_->sensordata[gyro_adr_ + 1], d_->sensordata[gyro_adr_ + 2]);
  t.f_I = Vec3(d_->sensordata[accel_adr_], d_->sensordata[accel_adr_ + 1],
               d_->sensordata[accel_adr_ + 2]);
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    t.q[i] = d_->qpos[qpos_adr_[i]];
    t.current[i] = servo_out_[i].current;
    t.overload[i] = servo_state_[i].overloaded;
  }
  t.battery_voltage = power_.voltage;
  t.battery_current = power_.current;
  const Pose3 X = X_WB();
  t.p_WB = X.translation();
  t.R_WB = X.linear();
  t.v_WB = v_WB();
  // The free joint's angular velocity is already expressed in the body frame.
  t.omega_WB_B = Vec3(d_->qvel[root_dof_ + 3], d_->qvel[root_dof_ + 4], d_->qvel[root_dof_ + 5]);
  sensors_.Sample(t);
}

StepStatus World::Step() {
  if (diverged_) return StepStatus::kDiverged;
  UpdateFootFriction();
  // Stones wake or fall asleep on the state the period starts from (a pose set between steps
  // included); the margin covers what moves during the period.
  stone_sleep_->Update(m_, d_, control_period_);
  for (int s = 0; s < substeps_; ++s) {
    UpdateServoBus();
    ServoBusPower bus;
    ApplyServos(bus);
    ApplyGrass();
    stone_sleep_->HoldSleeping(d_);
    mj_step(m_, d_);
    if (!CheckHealth()) {
      diverged_ = true;
      return StepStatus::kDiverged;
    }
    power_ = ComputeBatteryPower(config_.power, bus);
    SampleSensors();
  }
  return fallen() ? StepStatus::kFallen : StepStatus::kOk;
}

double World::time() const { return d_->time; }

Pose3 World::X_WB() const {
  const double* q = d_->qpos + root_qpos_;
  Pose3 X = Pose3::Identity();
  X.translation() = Vec3(q[0], q[1], q[2]);
  X.linear() = q_WB().toRotationMatrix();
  return X;
}

Eigen::Quaterniond World::q_WB() const {
  const double* q = d_->qpos + root_qpos_;
  return Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized();
}

Vec3 World::v_WB() const {
  const double* v = d_->qvel + root_dof_;
  return Vec3(v[0], v[1], v[2]);
}

std::array<double, kNumJoints> World::joint_positions() const {
  std::array<double, kNumJoints> q{};
  for (std::size_t i = 0; i < kNumJoints; ++i) q[i] = d_->qpos[qpos_adr_[i]];
  return q;
}

bool World::fallen() const {
  const Pose3 X = X_WB();
  const double tilt = std::acos(std::clamp(X.linear()(2, 2), -1.0, 1.0));
  return tilt > config_.fall.max_tilt ||
         (!fall_by_tilt_only_ && body_height() < config_.fall.min_body_height);
}

double World::body_height() const {
  // Above the mean ground height under the six feet: the legs' support. The ground straight
  // below the body is the wrong reference on blocks taller than the clearance, which the body
  // passes over with its feet on lower blocks.
  const Vec3 p = X_WB().translation();
  double ground = 0.0;
  for (LegId leg : kAllLegs) {
    const double* f = d_->geom_xpos + 3 * foot_geom_[leg];
    ground += terrain_.hfield.HeightAt(f[0], f[1]);
  }
  return p.z() - ground / kNumLegs;
}

PerLeg<Vec3> World::foot_velocities() const {
  PerLeg<Vec3> v;
  for (LegId leg : kAllLegs) {
    double vel[6];
    mj_objectVelocity(m_, d_, mjOBJ_GEOM, foot_geom_[leg], vel, 0);
    v[leg] = Vec3(vel[3], vel[4], vel[5]);
  }
  return v;
}

double FrictionUse(const double f_contact[3], double mu) {
  if (!(f_contact[0] > 0.0) || !(mu > 0.0)) return 0.0;
  return std::hypot(f_contact[1], f_contact[2]) / (mu * f_contact[0]);
}

PerLeg<FootContact> World::foot_contacts() const {
  PerLeg<FootContact> feet;
  for (int c = 0; c < d_->ncon; ++c) {
    const mjContact& con = d_->contact[c];
    for (LegId leg : kAllLegs) {
      const int g = foot_geom_[leg];
      if (con.geom1 != g && con.geom2 != g) continue;
      // mj_contactForce gives the force of geom1 on geom2 in the contact frame (rows of
      // con.frame are the frame axes in W, the first the normal from geom1 to geom2).
      double f[6];
      mj_contactForce(m_, d_, c, f);
      Vec3 f_W = Vec3::Zero();
      for (int r = 0; r < 3; ++r) {
        f_W += f[r] * Vec3(con.frame[3 * r], con.frame[3 * r + 1], con.frame[3 * r + 2]);
      }
      FootContact& foot = feet[leg];
      foot.in_contact = true;
      foot.f_W += con.geom2 == g ? f_W : -f_W;
      // Elliptic or pyramidal, mj_contactForce returns the force in the contact frame, and
      // con.friction[0] is the tangential coefficient of the geom pair.
      const double use = FrictionUse(f, con.friction[0]);
      if (use > 0.0) {
        foot.f_normal += f[0];
        foot.f_t_over_mu += use * f[0];
      }
    }
  }
  return feet;
}

const double* World::data_qpos() const { return d_->qpos; }

int World::nq() const { return m_->nq; }

}  // namespace weaver::sim
