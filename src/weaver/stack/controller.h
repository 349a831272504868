#pragma once
/// The hybrid controller of Figure 4 as one object that does not know whether it drives a
/// simulator or a robot: stack::Measurements in, 30 servo goal positions out.
///
/// Update() (control rate) runs named stages over one ControllerData, as mj_forward runs its
/// stages over mjData:
///   Supervise     fault detection and responses (stack/supervisor.h): a lost camera falls
///                 back to proprioception, a lost IMU or bus or a servo error sits the robot
///                 down and turns torque off (the safe stop), bad readings hold the goals
///   Estimate      attitude from the IMU, per-leg q, p_BF, J, foot force (1) (estimation/),
///                 body pose from the selected odometry (controller.odometry); with vio, the
///                 leg-inertial pose under the visual-inertial odometry's correction
///                 (stack/vio_feed.h), and a lost odometry stops the robot
///   Assess        stability margin (NESM, Hirose et al. 2001) of the measured stance feet;
///                 the walking speed is scaled down for the next step when the last step's
///                 margin fell below controller.nesm_slow_below
///   Navigate      path follower (3)-(8) -> body twist command (scaled by Assess)
///   Perceive      highest r_e, h_e of the terrain map around the body (sec 4.3.1) and the
///                 latest r_p, h_p of proprioception
///   Adapt         (19)-(22): c_virt, f_stride, h_stride
///   Stride        stride trajectory generator (9): reference feet in B, stance phases
///   Proprioceive  proprioceptive perception (14)-(18), Algorithm 1, on this tick's feet
///   Incline       inclination controller (sec 4.2.3), amortised over ticks
///   Comply        impedance (10)-(11) per leg on the pattern of the inclination controller
///   SolveLegs     leg IK -> joint goals
/// No heap, no throw, no I/O in Update().
/// ProcessStereoFrame() (camera rate): the visual-inertial odometry's frame (vio/), then
/// stereo -> DEM -> r_e, h_e (12)-(13) -> terrain map, with the camera mount X_BC and
/// intrinsics of the robot model.

#include <array>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "weaver/adaptation/adaptation.h"
#include "weaver/common/types.h"
#include "weaver/control/inclination_controller.h"
#include "weaver/estimation/bus_aligned_feet.h"
#include "weaver/estimation/leg_inertial_odometry.h"
#include "weaver/estimation/leg_state.h"
#include "weaver/estimation/odometry.h"
#include "weaver/gait/stride_generator.h"
#include "weaver/kinematics/leg_kinematics.h"
#include "weaver/model/robot_model.h"
#include "weaver/navigation/path_follower.h"
#include "weaver/perception/exteroceptive.h"
#include "weaver/perception/proprioceptive.h"
#include "weaver/perception/terrain_map.h"
#include "weaver/stack/measurements.h"
#include "weaver/stack/stack_config.h"
#include "weaver/stack/supervisor.h"

namespace weaver::control {
class ImpedanceController;
}  // namespace weaver::control

namespace weaver::stack {
class VioFeed;
}  // namespace weaver::stack

namespace weaver::vio {
class OdometryLogWriter;
struct VioCounters;
}  // namespace weaver::vio

namespace weaver::stack {

/// Fault counters of the controller; every run reports them (summary.json "faults").
struct ControllerFaults {
  std::uint64_t ticks = 0;            ///< Update() calls
  std::uint64_t ik_clamped = 0;       ///< leg IK solutions clamped to joint limits
  std::uint64_t ik_out_of_reach = 0;  ///< leg IK targets out of reach
  std::uint64_t nan_rejected = 0;     ///< ticks whose measurements had NaN/inf (held last goals)
  std::uint64_t stale_joints = 0;     ///< ticks with joint data older than stale_timeout
  std::uint64_t stale_imu = 0;        ///< ticks with IMU data older than stale_timeout
  std::uint64_t invalid_pose = 0;     ///< ticks without a valid pose estimate
  std::uint64_t stride_rejected = 0;  ///< stride generator input rejections
  /// Stance legs' ticks with the aligned foot orientation (inclination.foot_orientation:
  /// aligned); the denominator of orientation_fallback.
  std::uint64_t stance_aligned_ticks = 0;
  /// Of those, ticks where the aligned orientation did not reach the foot target exactly: the
  /// nearest reachable orientation on the way to the vertical tarsus was used instead.
  std::uint64_t orientation_fallback = 0;
  std::uint64_t impedance_clamped = 0;      ///< impedance deflections that hit max_deflection
  std::uint64_t impedance_rejected = 0;     ///< impedance updates with a non-finite force
  std::uint64_t stereo_frames = 0;          ///< camera frames processed
  std::uint64_t stereo_invalid = 0;         ///< frames whose estimate was flagged invalid
  std::uint64_t stereo_rejected = 0;        ///< frames whose size did not match the intrinsics
  std::uint64_t nesm_slowdown = 0;          ///< ticks walked slower because of a low NESM
  std::uint64_t out_of_range_rejected = 0;  ///< ticks rejected for an out-of-range reading
  std::uint64_t stereo_frozen = 0;          ///< frames not used: their stamp did not advance
  std::uint64_t camera_fallback_ticks = 0;  ///< ticks on proprioception for a lost camera
  std::uint64_t gyro_replaced_ticks = 0;    ///< ticks with the gyro replaced by the attitude
  std::uint64_t safe_stop_ticks = 0;        ///< ticks of the safe stop (sitting down)
  // controller.odometry: vio (zero otherwise).
  std::uint64_t vio_frames = 0;             ///< stereo frames through the odometry
  std::uint64_t vio_blind_frames = 0;       ///< of those, too few features: IMU and legs only
  std::uint64_t vio_tracking_losses = 0;    ///< transitions from tracking to blind
  std::uint64_t vio_diverged = 0;           ///< frames the estimator judged diverged
  std::uint64_t vio_leg_disagreements = 0;  ///< of those, the window disagreeing with the legs
  std::uint64_t vio_restarts = 0;           ///< windows started again after a divergence
  std::uint64_t vio_blind_ticks = 0;        ///< ticks with the odometry blind

  /// The single field list: summary.json's fault map and any other listing are generated
  /// from it (names are part of the JSON contract).
  template <class V>
  void VisitFields(V& v) const {
    v("ticks", ticks);
    v("ik_clamped", ik_clamped);
    v("ik_out_of_reach", ik_out_of_reach);
    v("nan_rejected", nan_rejected);
    v("stale_joints", stale_joints);
    v("stale_imu", stale_imu);
    v("invalid_pose", invalid_pose);
    v("stride_rejected", stride_rejected);
    v("stance_aligned_ticks", stance_aligned_ticks);
    v("orientation_fallback", orientation_fallback);
    v("impedance_clamped", impedance_clamped);
    v("impedance_rejected", impedance_rejected);
    v("stereo_frames", stereo_frames);
    v("stereo_invalid", stereo_invalid);
    v("stereo_rejected", stereo_rejected);
    v("nesm_slowdown", nesm_slowdown);
    v("out_of_range_rejected", out_of_range_rejected);
    v("stereo_frozen", stereo_frozen);
    v("camera_fallback_ticks", camera_fallback_ticks);
    v("gyro_replaced_ticks", gyro_replaced_ticks);
    v("safe_stop_ticks", safe_stop_ticks);
    v("vio_frames", vio_frames);
    v("vio_blind_frames", vio_blind_frames);
    v("vio_tracking_losses", vio_tracking_losses);
    v("vio_diverged", vio_diverged);
    v("vio_leg_disagreements", vio_leg_disagreements);
    v("vio_restarts", vio_restarts);
    v("vio_blind_ticks", vio_blind_ticks);
  }
};

/// The stages of Controller::Update in the order they run (docs/architecture.md).
enum class ControllerStage {
  kSupervise,
  kEstimate,
  kAssess,
  kNavigate,
  kPerceive,
  kAdapt,
  kStride,
  kProprioceive,
  kIncline,
  kComply,
  kSolveLegs,
};
/// Number of ControllerStage values.
inline constexpr int kNumControllerStages = 11;
/// Names of ControllerStage for benchmarks and logs (index = enumerator).
inline constexpr std::array<const char*, kNumControllerStages> kControllerStageNames = {
    "supervise", "estimate",     "assess",  "navigate", "perceive",  "adapt",
    "stride",    "proprioceive", "incline", "comply",   "solve_legs"};
/// Wall time of each stage of one Update [us]; 0 for a stage the tick did not reach.
using StageTimes = std::array<double, kNumControllerStages>;

/// Outcome of one control tick.
enum class ControllerStatus {
  kOk,        ///< goals computed from fresh measurements
  kDegraded,  ///< goals computed, but some data was stale or the pose invalid (see faults)
  kRejected,  ///< non-finite measurements or dt <= 0: the last goals are held
  kStopping,  ///< the safe stop is sitting the robot down (or has turned torque off)
};

/// Name of a ControllerStatus for logs ("ok", "degraded", "rejected").
constexpr std::string_view ControllerStatusName(ControllerStatus s) {
  switch (s) {
    case ControllerStatus::kOk:
      return "ok";
    case ControllerStatus::kDegraded:
      return "degraded";
    case ControllerStatus::kRejected:
      return "rejected";
    case ControllerStatus::kStopping:
      return "stopping";
  }
  return "unknown";
}

/// Everything one tick computes, stage by stage (the mjData of the controller). Read-only to
/// users through Controller::data(); each stage writes only its own block.
struct ControllerData {
  // Supervise.
  bool camera_fallback = false;     ///< a lost camera: perception on proprioception only
  bool gyro_from_attitude = false;  ///< the gyro is not trusted: rates from the attitude
  bool safe_stop = false;           ///< the safe stop is under way or done
  // Estimate.
  double t = 0.0;                       ///< robot clock of the tick [s]
  double roll = 0.0;                    ///< body roll from the IMU [rad] (R_WB z-y-x)
  double pitch = 0.0;                   ///< body pitch from the IMU [rad]
  double imu_yaw = 0.0;                 ///< body yaw from the IMU (drifts) [rad]
  Vec3 omega_B = Vec3::Zero();          ///< body angular rate in B [rad/s]
  PerLeg<estimation::LegState> legs{};  ///< q, p_BF, J_L, F of (1) per leg, once per tick
  estimation::PoseEstimate pose;        ///< navigation pose of the selected odometry
  /// The VIO's pose when it runs beside ground-truth navigation (controller.vio_beside_truth);
  /// invalid otherwise. Nothing in the controller reads it.
  estimation::PoseEstimate beside_truth;
  /// Health of the visual-inertial odometry (vio::VioHealth: 0 tracking, 1 blind, 2 lost);
  /// 0 for the other sources.
  std::uint8_t vio_health = 0;
  // Assess.
  double nesm = 0.0;           ///< NESM of this tick's support feet [m] (0 with < 3 support feet)
  double nesm_step_min = 0.0;  ///< lowest NESM of the last completed step [m] (0 before one)
  double speed_scale = 1.0;    ///< factor on the path follower's twist from the margin [-]
  // Navigate.
  navigation::PathCommand path;  ///< path follower output (3)-(8)
  bool walking = false;          ///< past startup, on the path, with a valid pose
  // Perceive.
  adaptation::TerrainSignals terrain;  ///< r_e, h_e (terrain map), r_p, h_p (proprioception)
  bool terrain_known = false;          ///< the map had data around the body
  // Adapt.
  adaptation::AdaptationOutput adaptation;  ///< (19)-(22)
  // Stride.
  gait::BodyTwist twist;  ///< executed by the stride generator
  PerLeg<bool> stance{};  ///< foot nominally on the ground (all down at the tripod switch)
  /// Foot on the ground as the odometry takes it: stance by the previous tick's schedule and
  /// loaded (controller.stance_load_min along gravity, by the foot force of (1)).
  PerLeg<bool> contact{};
  int num_stance = 0;  ///< legs in stance at the end of the tick
  // Proprioceive.
  perception::ProprioceptiveState proprio;  ///< features, r_p, h_p (14)-(18), Algorithm 1
  // Incline.
  double body_roll_target = 0.0;    ///< [rad]
  double body_pitch_target = 0.0;   ///< [rad]
  Vec2 com_shift_G = Vec2::Zero();  ///< [m]
  // Comply.
  PerLeg<double> F_z{};      ///< ground reaction along z_L from (1) [N]
  PerLeg<double> delta_z{};  ///< impedance output (10) [m]
  PerLeg<Vec3> p_BF_cmd{};   ///< foot tip command in B [m]
  // SolveLegs.
  PerLeg<kinematics::FootOrientation> foot_orientation{};  ///< (delta_d, beta_d) used
  /// Share of the way from the vertical tarsus to the aligned orientation that was reached per
  /// leg: 1 aligned, 0 vertical (SolveLegs) [-].
  PerLeg<double> alignment{};
  PerLeg<Vec3> p_LF_cmd{};                   ///< foot tip target handed to the IK, in L [m]
  PerLeg<kinematics::IkStatus> ik_status{};  ///< IK outcome per leg
};

/// Older name of the tick data, kept for the loggers that read it.
using ControllerTelemetry = ControllerData;

/// The controller (see the file comment).
class Controller {
 public:
  /// Setup: may allocate; the model carries the camera mount X_BC and intrinsics.
  Controller(const StackConfig& config, const model::RobotModel& model);
  /// Releases the buffers.
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Sets the waypoints in W (setup; may allocate, throws std::invalid_argument on < 2).
  void SetPath(const std::vector<Vec2>& waypoints_W);
  /// Starts the odometry (leg-inertial, and the visual-inertial one on top of it) at a known
  /// pose (setup; the start of the course). Without it, the odometry starts at the first tick
  /// from the external pose if there is one, else at the origin with the IMU attitude.
  void SetInitialPose(const estimation::PoseEstimate& initial);
  /// Records the visual-inertial odometry's inputs and results into `log` (setup, before
  /// SetInitialPose; vio/odometry_log.h). Returns false when this controller runs no VIO.
  bool set_vio_log(vio::OdometryLogWriter* log);

  /// One control tick of length dt [s]. Never throws, never allocates. The goals are in
  /// commands() afterwards (held from the last good tick when the status is kRejected).
  ControllerStatus Update(const Measurements& m, double dt);

  /// From now on every Update writes the wall time of each of its stages into `*times`
  /// (nullptr, the default: off). For benchmarks: it costs one clock read per stage.
  void set_stage_timer(StageTimes* times) { stage_times_ = times; }

  /// One stereo frame (camera rate): exteroceptive perception with the pose of the last
  /// Update and the model's camera, then r_e, h_e into the terrain map.
  const perception::ExteroceptiveResult& ProcessStereoFrame(const StereoFrame& frame);

  /// The joint goals of the last tick (the standing posture before the first).
  const JointCommands& commands() const { return commands_; }
  /// The data of the last tick, stage by stage.
  const ControllerData& data() const { return data_; }
  /// The pose judged against the truth: the navigation pose, or the VIO's beside ground-truth
  /// navigation (controller.vio_beside_truth).
  const estimation::PoseEstimate& evaluated_pose() const {
    return config_.controller.vio_beside_truth ? data_.beside_truth : data_.pose;
  }
  /// The same (older name).
  const ControllerTelemetry& telemetry() const { return data_; }
  /// Result of the last stereo frame (before it entered the map).
  const perception::ExteroceptiveResult& last_frame() const { return last_frame_; }
  /// Fault counters since construction.
  const ControllerFaults& faults() const { return faults_; }
  /// The visual-inertial odometry's counters and frame times (nullptr unless
  /// controller.odometry is vio).
  const vio::VioCounters* vio_counters() const;
  /// The visual-inertial odometry's feed (nullptr unless controller.odometry is vio).
  const VioFeed* vio_feed() const { return vio_feed_.get(); }
  /// The configuration.
  const StackConfig& config() const { return config_; }
  /// The robot model (legs, camera).
  const model::RobotModel& model() const { return model_; }
  /// The last waypoint has been reached.
  bool finished() const { return data_.path.finished; }
  /// The safe stop has sat the robot down and turned torque off: nothing more to do.
  bool stopped() const { return stopped_; }
  /// The fault monitor: its event log and the reason of a safe stop.
  const Supervisor& supervisor() const { return supervisor_; }
  /// Joint goals of the nominal standing posture (also the output before the first tick).
  const std::array<double, kNumJoints>& standing_goals() const { return standing_goals_; }

 private:
  /// Runs `stage` as the ControllerStage `id`, timed when the stage timer is on.
  template <class F>
  void Timed(ControllerStage id, F&& stage);
  void SafeStop(double t);
  void Estimate(const Measurements& m, double dt);
  void EstimatePose(const Measurements& m, double dt);
  void EstimateVioPose(const Measurements& m, bool leg_support, double carried, double dt);
  void ProcessVioFrame(const StereoFrame& frame);
  void ProcessVioBlindFrame(double stamp);
  void CopyVioCounters();
  void Assess();
  void Navigate();
  void Perceive();
  void Adapt();
  void Stride(double dt);
  void Proprioceive();
  void Incline();
  void Comply(double dt);
  void SolveLegs();

  StackConfig config_;
  model::RobotModel model_;
  double weight_;  ///< the robot's weight, total mass times g [N]
  navigation::PathFollower follower_;
  gait::StrideGenerator stride_;
  gait::StrideOutput stride_out_;
  perception::ProprioceptivePerception proprio_;
  std::unique_ptr<perception::ExteroceptivePerception> extero_;
  perception::TerrainMap terrain_map_;
  perception::ExteroceptiveResult last_frame_;
  std::array<std::unique_ptr<control::ImpedanceController>, kNumLegs> impedance_;
  std::unique_ptr<control::InclinationController> inclination_;
  estimation::LegInertialOdometry leg_odometry_;
  /// The feet at one instant for the leg odometry, from the two staggered buses.
  estimation::BusAlignedFeet aligned_feet_;
  std::unique_ptr<VioFeed> vio_feed_;  ///< controller.odometry: vio
  bool odometry_started_ = false;
  double last_plane_a_ = 0.0;
  double last_plane_b_ = 0.0;
  JointCommands commands_;
  std::array<double, kNumJoints> standing_goals_{};
  ControllerData data_;
  ControllerFaults faults_;
  Supervisor supervisor_;
  adaptation::AdaptationConfig proprio_fallback_;   ///< adaptation while the camera is lost
  std::array<double, kNumJoints> sitting_goals_{};  ///< controller.sit_height
  std::array<double, kNumJoints> stop_from_{};      ///< goals when the safe stop began
  double stop_start_ = -1.0;
  bool stopped_ = false;
  double walk_start_ = -1.0;
  double nesm_running_min_ = 0.0;      ///< lowest NESM since the last tripod switch [m]
  bool nesm_step_started_ = false;     ///< a step (tripod switch to tripod switch) is under way
  bool nesm_step_known_ = false;       ///< a step has completed: nesm_step_min is valid
  StageTimes* stage_times_ = nullptr;  ///< set_stage_timer
};

}  // namespace weaver::stack
