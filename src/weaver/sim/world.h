#pragma once
/// The simulated Weaver: MuJoCo physics of the generated model, servo models on every joint,
/// sensors, power, grass drag and the fall / divergence rules. The controller sees only
/// SetJointGoals() and readings(); the rest is ground truth for tests and diagnostics.

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "weaver/common/types.h"
#include "weaver/model/leg_id.h"
#include "weaver/model/robot_model.h"
#include "weaver/sim/camera_config.h"
#include "weaver/sim/mujoco_fwd.h"
#include "weaver/sim/power.h"
#include "weaver/sim/sensors.h"
#include "weaver/sim/servo.h"
#include "weaver/sim/sim_config.h"
#include "weaver/sim/stone_sleep.h"
#include "weaver/sim/terrain.h"

namespace weaver::sim {

/// Ground-truth contact of one foot sphere with the terrain.
struct FootContact {
  bool in_contact = false;  ///< the foot sphere touches the terrain
  Vec3 f_W = Vec3::Zero();  ///< total force of the ground on the foot, in W [N]
  /// Normal load of the foot, summed over its contacts [N], and their tangential forces
  /// divided by the pair's friction coefficient, |f_t| / mu, summed likewise [N]: the foot uses
  /// the share f_t_over_mu / f_normal of Coulomb's cone (FrictionUse), 1 at the edge where it
  /// slides. A foot that moves well inside the cone creeps (MuJoCo's soft contacts).
  double f_normal = 0.0;
  double f_t_over_mu = 0.0;
  /// The share of the cone the foot uses [-]; 0 without normal load.
  double friction_use() const { return f_normal > 0.0 ? f_t_over_mu / f_normal : 0.0; }
};

/// |f_t| / (mu f_n) of a contact force given in its contact frame (normal, tangent 1, tangent 2)
/// [-]; 0 without normal load or friction. Above 1 only by the solver's tolerance.
double FrictionUse(const double f_contact[3], double mu);

/// Outcome of one control period.
enum class StepStatus {
  kOk,
  kFallen,    ///< tilt or body height beyond FallConfig (the run has failed)
  kDiverged,  ///< MuJoCo raised a warning or the state became non-finite (see failure())
};

/// One simulated robot on one terrain. Not copyable; one thread at a time.
class World {
 public:
  /// Generates the physics MJCF (no decoration), loads it from an in-memory file, fills the
  /// heightfield and puts the robot at config.physics.start_xy in the IK standing pose
  /// (StanceJointAngles), feet start_clearance above the highest ground under them. `seed`
  /// drives the sensor noise. Throws std::runtime_error if MuJoCo rejects the model.
  World(const model::RobotModel& robot, const SimConfig& config, const Terrain& terrain,
        const CameraConfig& camera, std::uint64_t seed);
  /// Frees the MuJoCo model and data.
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Servo goal positions [rad] in JointIndex order. Each goal is clamped to its joint limits
  /// and quantised to encoder counts like a Dynamixel goal, then waits for its bus: bus b
  /// (BusOf) sends the latest goals of its legs at the bus rate (sensors.joints.rate, bus 2 half
  /// a period after bus 1, sec 3.1) and the servos apply them sensors.joints.goal_latency later.
  void SetJointGoals(const std::array<double, kNumJoints>& q_goal);
  /// Advances one control period (1 / control_rate): per physics step, servo torques from the
  /// goals, grass drag, mj_step, sensors. After divergence it does nothing and returns
  /// kDiverged again. No heap allocation.
  StepStatus Step();

  /// What the controller may read.
  const SensorReadings& readings() const { return sensors_.readings(); }
  /// Simulation time [s].
  double time() const;
  /// Control period [s] and physics steps per period.
  double control_period() const { return control_period_; }
  /// Physics steps per control period.
  int substeps() const { return substeps_; }

  /// Ground truth per foot (contact flag and ground reaction force).
  PerLeg<FootContact> foot_contacts() const;
  /// Velocity of each foot sphere's centre in W [m/s].
  PerLeg<Vec3> foot_velocities() const;
  /// Tilt of z_B from vertical beyond fall.max_tilt, or the body origin less than
  /// fall.min_body_height above the ground under its feet (body_height; current state).
  bool fallen() const;
  /// Body origin above the mean ground height under the six feet [m].
  double body_height() const;
  /// A MuJoCo warning or a non-finite state ended the run; failure() says which.
  bool diverged() const { return diverged_; }
  /// Why the run diverged (empty otherwise).
  const std::string& failure() const { return failure_; }

  /// Ground-truth pose of B in W and velocity of its origin in W [m/s].
  Pose3 X_WB() const;
  /// The orientation of X_WB() as the unit quaternion it is computed from (bit-identical
  /// rotation: q_WB().toRotationMatrix() == X_WB().linear()).
  Eigen::Quaterniond q_WB() const;
  /// Velocity of the body origin in W [m/s].
  Vec3 v_WB() const;
  /// True joint positions [rad] and the goals currently held (after clamping/quantising).
  std::array<double, kNumJoints> joint_positions() const;
  /// The goals currently held (after clamping and quantising) [rad].
  const std::array<double, kNumJoints>& joint_goals() const { return goals_; }
  /// The standing pose the world starts in [rad].
  const std::array<double, kNumJoints>& standing_pose() const { return standing_pose_; }
  /// Servo outputs of the last physics step (torque, current, power), JointIndex order.
  const std::array<ServoOutput, kNumJoints>& servo_outputs() const { return servo_out_; }
  /// Servo states (backlash, overload timer, Overload error, Torque Enable), JointIndex order.
  const std::array<ServoState, kNumJoints>& servo_states() const { return servo_state_; }
  /// Constants of each servo at the bus voltage, JointIndex order.
  const std::array<ServoParams, kNumJoints>& servo_params() const { return servo_; }
  /// Writes Torque Enable on servo i (JointIndex): clears its Overload error.
  void EnableServoTorque(int i);
  /// Writes Torque Disable on servo i (JointIndex): it delivers no torque until enabled.
  void DisableServoTorque(int i);
  /// Judges a fall by the tilt alone (true) or also by fall.min_body_height (false, the
  /// default): a robot that sits down on purpose has its body low without having fallen.
  void SetFallByTiltOnly(bool tilt_only) { fall_by_tilt_only_ = tilt_only; }
  /// Power at the battery during the last physics step.
  const PowerBreakdown& power() const { return power_; }
  /// Total mass from the loaded model [kg].
  double mass() const { return mass_; }

  /// Moves the robot (joints unchanged) to pose X_WB at rest, e.g. to test the fall rule.
  void SetBodyPose(const Pose3& X_WB);

  /// The physics model and data, for the renderer and diagnostics. Opaque here.
  /// Generalised positions (free joint, then the 30 hinges) and their count, for the viewer's
  /// recordings and replays (experiments/recording.h) without MuJoCo headers.
  const double* data_qpos() const;
  int nq() const;
  const mjModel* model() const { return m_; }
  /// The physics data (opaque here).
  const mjData* data() const { return d_; }
  /// The loose stones' sleeping (sim.physics.stone_sleep): counts, and which sleep now.
  const StoneSleep& stone_sleep() const { return *stone_sleep_; }

 private:
  void LookUpIds();
  void PlaceStanding();
  void UpdateServoBus();
  void ApplyServos(ServoBusPower& bus);
  void ApplyGrass();
  void UpdateFootFriction();
  bool CheckHealth();
  void SampleSensors();

  model::RobotModel robot_;
  SimConfig config_;
  bool fall_by_tilt_only_ = false;
  Terrain terrain_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  SensorModel sensors_;
  double control_period_ = 0.0;
  int substeps_ = 1;
  double mass_ = 0.0;

  std::array<int, kNumJoints> qpos_adr_{};
  std::array<int, kNumJoints> dof_adr_{};
  std::array<int, kNumJoints> actuator_{};
  std::array<int, kNumJoints> link_body_{};
  std::array<ServoParams, kNumJoints> servo_{};
  std::array<model::JointLimit, kNumJoints> limits_{};
  PerLeg<int> foot_geom_{};
  int torso_ = -1;
  int root_qpos_ = 0;
  int root_dof_ = 0;
  int gyro_adr_ = 0;
  int accel_adr_ = 0;
  int quat_adr_ = 0;

  std::array<double, kNumJoints> goals_{};          ///< held by the servos
  std::array<double, kNumJoints> pending_goals_{};  ///< last written by the controller
  std::array<double, kNumJoints> in_flight_{};      ///< sent on a bus, not yet applied
  std::array<double, 2> bus_apply_at_{};            ///< when a bus's goals take effect [s]
  std::array<bool, 2> bus_in_flight_{};
  std::array<std::int64_t, 2> bus_next_{};  ///< index of the next bus cycle
  std::array<ServoState, kNumJoints> servo_state_{};
  /// Elastic grass: anchor (x, y) in W of the stems each link is bending, and whether set.
  std::array<Vec2, kNumJoints> grass_anchor_{};
  std::array<bool, kNumJoints> grass_engaged_{};
  std::array<double, kNumJoints> standing_pose_{};
  std::array<ServoOutput, kNumJoints> servo_out_{};
  std::unique_ptr<StoneSleep> stone_sleep_;
  PowerBreakdown power_;
  SensorTruth truth_;
  bool diverged_ = false;
  std::string failure_;
};

}  // namespace weaver::sim
