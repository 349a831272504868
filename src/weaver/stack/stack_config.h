#pragma once
/// Configuration of the whole controller of Figure 4: one section per component, plus the
/// stack's own settings (YAML section "controller").

#include "weaver/adaptation/adaptation_config.h"
#include "weaver/common/config.h"
#include "weaver/control/impedance_controller.h"
#include "weaver/control/inclination_controller.h"
#include "weaver/estimation/odometry.h"
#include "weaver/gait/stride_generator.h"
#include "weaver/model/robot_config.h"
#include "weaver/navigation/path_follower.h"
#include "weaver/perception/exteroceptive.h"
#include "weaver/perception/proprioceptive.h"
#include "weaver/perception/terrain_map.h"
#include "weaver/vio/vio_config.h"

namespace weaver::stack {

/// Settings of the composition itself.
struct ControllerConfig {
  double startup_time = 1.0;        ///< stand still this long before walking [s]
  double stale_timeout = 0.1;       ///< joint or IMU data older than this is stale [s]
  bool inclination_enabled = true;  ///< sec 4.2.3 body posture and foot orientation
  /// Where the path follower's and the terrain map's pose comes from: vio (stereo-visual-
  /// inertial-leg odometry, the paper's sec 4.1.1 with leg factors), leg-inertial (IMU yaw +
  /// stance-leg kinematics) or ground-truth (simulator pose; ablations only, labelled in every
  /// output).
  /// Default vio, the paper's kind of estimate. On the grass course the cameras are blind for
  /// most frames and the window runs on the IMU and the loaded stance legs: it drifts more than
  /// on the testbed there, but every run finishes (docs/vio.md).
  estimation::OdometrySource odometry = estimation::OdometrySource::kVio;
  /// With odometry ground-truth: the visual-inertial odometry runs beside it on the same
  /// measurements and frames and is evaluated against the truth, but nothing navigates, maps or
  /// stops on it. The robot's path then does not depend on the estimator, so variants of it
  /// (`--set vio...`) are compared on the same path, as on a recorded dataset (an ablation;
  /// every output says so). Off by default.
  bool vio_beside_truth = false;
  /// A foot the gait holds in stance counts as on the ground for the odometries (leg-inertial,
  /// and through it vio's leg factor) only while the ground force of (1) along gravity is at
  /// least this [N]; 0 takes the gait schedule alone. Chosen: the mean error of that estimate
  /// on a stance foot walking flat ground, 8.3 N of 25.4 N (docs/results.md, section 8), so a
  /// foot read as loaded carries weight. A scheduled stance foot that has lifted early, not yet
  /// landed, or hangs over a hole moves with the leg, not with the ground, and made the legs
  /// overstate the speed by half in high grass (docs/vio.md).
  double stance_load_min = 8.0;
  /// The next step is walked slower when the last step's lowest NESM fell below this [m]; 0
  /// turns the rule off. Chosen (the paper gives no bound) so that the rule never acts on flat
  /// ground: 60 % of the lowest per-step NESM minimum measured walking flat ground on the
  /// Table 2 grid (0.0128 m; docs/paper_to_code.md).
  double nesm_slow_below = 0.008;
  /// Lowest factor on the walking speed the NESM rule applies [-] (chosen).
  double nesm_min_speed_scale = 0.5;
  // Supervise (stack/supervisor.h): fault detection and responses (issue 14).
  /// Without a valid stereo frame this long, a camera mode falls back to proprioceptive
  /// perception [s]. Chosen: five frame periods of the 5 Hz camera.
  double camera_timeout = 1.0;
  /// Gyro residual against the attitude's rate, low-passed over gyro_bias_window, beyond which
  /// the gyro is not trusted [rad/s]. Chosen: 2.9 deg/s. The IMU's own filter integrates the
  /// gyro, so the residual is its gravity correction: at rest the horizontal turn-on bias
  /// (0.25 deg/s per axis, 1 sigma, 3DM-GX3-25 data sheet; about 0.35 deg/s over two axes),
  /// walking accelerations a_h / (g tau) on top (sim/sensors.h); the limit is 8 times the former.
  double gyro_bias_limit = 0.05;
  double gyro_bias_window = 0.5;  ///< time constant of that low-pass [s] (chosen)
  /// Battery data older than this counts as a lost power sensor [s]: ten periods of its 20 Hz.
  double power_timeout = 0.5;
  /// A joint reading further than this outside its limits is a sensor fault [rad]. Chosen: the
  /// servos cannot get there (the backends clamp goals to the limits), whereas an overshoot of
  /// a few degrees under load can.
  double out_of_range_margin = 0.2;
  /// Servo errors (overload, overheating, voltage, torque dropped) and dead legs stop the robot
  /// safely. Off: they are logged only.
  bool stop_on_servo_error = true;
  /// Body origin above the foot tips when the safe stop has sat the robot down [m], as
  /// hardware safety.sit_height (half the body's 0.04 m thickness: the belly on the ground).
  double sit_height = 0.02;
  double sit_time = 3.0;  ///< ramp of the safe stop from the present goals to sitting [s]

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    v.Field("startup_time", startup_time, {"s", {0.0, 60.0}, "stand still before walking"});
    v.Field("stale_timeout", stale_timeout,
            {"s", {0.001, 10.0}, "sensor data older than this is stale"});
    v.Field("inclination_enabled", inclination_enabled,
            {"-", {}, "enable the inclination controller (sec 4.2.3)"});
    v.Enum("odometry", odometry, estimation::kOdometrySourceNames,
           "pose source of the path follower");
    v.Field(
        "vio_beside_truth", vio_beside_truth,
        {"-", {}, "with odometry ground-truth: also run and evaluate the VIO, unused (ablation)"});
    v.Field("stance_load_min", stance_load_min,
            {"N",
             {0.0, 1000.0},
             "odometry: a stance foot is on the ground above this load of (1) (0: gait only; "
             "chosen)"});
    v.Field("nesm_slow_below", nesm_slow_below,
            {"m",
             {0.0, 0.5},
             "walk slower when the last step's NESM fell below this (0: off; chosen)"});
    v.Field("nesm_min_speed_scale", nesm_min_speed_scale,
            {"-", {0.05, 1.0}, "lowest speed factor of the NESM rule (chosen)"});
    v.Field("camera_timeout", camera_timeout,
            {"s", {0.05, 60.0}, "no valid stereo frame this long: proprioceptive fallback"});
    v.Field("gyro_bias_limit", gyro_bias_limit,
            {"rad/s", {0.001, 10.0}, "gyro vs attitude rate residual that distrusts the gyro"});
    v.Field("gyro_bias_window", gyro_bias_window,
            {"s", {0.01, 10.0}, "low-pass time constant of the gyro residual"});
    v.Field("power_timeout", power_timeout,
            {"s", {0.01, 60.0}, "battery data older than this: power sensor lost"});
    v.Field("out_of_range_margin", out_of_range_margin,
            {"rad", {0.0, 3.0}, "joint reading this far outside its limits: sensor fault"});
    v.Field("stop_on_servo_error", stop_on_servo_error,
            {"-", {}, "servo errors and dead legs stop the robot safely"});
    v.Field("sit_height", sit_height,
            {"m", {0.0, 0.5}, "body origin above the foot tips after a safe stop"});
    v.Field("sit_time", sit_time, {"s", {0.1, 30.0}, "ramp of the safe stop to sitting"});
  }
  /// Whether the visual-inertial odometry runs: navigated on, or beside the truth.
  bool runs_vio() const { return odometry == estimation::OdometrySource::kVio || vio_beside_truth; }
  void Check(ConfigProblems& problems) const {
    if (vio_beside_truth && odometry != estimation::OdometrySource::kGroundTruth) {
      problems.Add("vio_beside_truth",
                   "is true, which needs odometry: ground-truth (the VIO runs beside it)");
    }
  }
};

/// Everything the controller needs, as one strict YAML document.
struct StackConfig {
  model::RobotConfig robot;                         ///< robot description
  ControllerConfig controller;                      ///< the composition itself
  navigation::PathFollowerConfig path_follower;     ///< sec 4.1.2
  gait::GaitConfig gait;                            ///< sec 4.2.1
  control::ImpedanceConfig impedance;               ///< (10)-(11)
  control::InclinationConfig inclination;           ///< sec 4.2.3
  perception::ExteroceptiveConfig exteroceptive;    ///< sec 4.3.1
  perception::TerrainMapConfig terrain_map;         ///< world-frame map of r_e, h_e
  perception::ProprioceptiveConfig proprioceptive;  ///< sec 4.3.2
  adaptation::AdaptationConfig adaptation;          ///< sec 4.3.3-4.3.4
  vio::VioConfig vio;                               ///< stereo-visual-inertial-leg odometry

  /// How long the robot stands at the start before it walks [s]: controller.startup_time, and
  /// navigating on the visual-inertial odometry at least vio.stand_time (its gyro bias learned
  /// at rest; beside the truth the walk stays the ground-truth one).
  double stand_time() const {
    const bool navigates_on_vio =
        controller.odometry == estimation::OdometrySource::kVio && !controller.vio_beside_truth;
    return navigates_on_vio && vio.stand_time > controller.startup_time ? vio.stand_time
                                                                        : controller.startup_time;
  }

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    v.Section("robot", robot,
              "robot description (Table 1; link lengths chosen, docs/paper_to_code.md)");
    v.Section("controller", controller, "composition of the hybrid controller (Figure 4)");
    v.Section("path_follower", path_follower, "lookahead path follower, sec 4.1.2, Appendix A");
    v.Section("gait", gait, "stride trajectory generator, sec 4.2.1");
    v.Section("impedance", impedance, "impedance controller (10)-(11), Appendix A");
    v.Section("inclination", inclination, "inclination controller, sec 4.2.3, Appendix A");
    v.Section("exteroceptive", exteroceptive, "stereo terrain perception (12)-(13), Appendix A");
    v.Section("terrain_map", terrain_map, "world-frame map of r_e, h_e (sec 4.3.1)");
    v.Section("proprioceptive", proprioceptive,
              "proprioceptive terrain perception (14)-(18), Algorithm 1");
    v.Section("adaptation", adaptation, "adaptation (19)-(22), Table 2, sec 4.3.4 modes");
    v.Section("vio", vio, "stereo-visual-inertial-leg odometry (controller.odometry: vio)");
  }
};

}  // namespace weaver::stack
