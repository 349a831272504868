#pragma once
/// Settings of the stereo-visual-inertial-leg odometry (YAML section "vio"), apart from the
/// classes they configure so that the controller's configuration does not pull in OpenCV or
/// Ceres.

#include <array>
#include <cstdint>

#include "weaver/vio/feature_tracker_config.h"
#include "weaver/vio/imu_preintegration.h"

namespace weaver::vio {

/// Estimator settings.
struct EstimatorConfig {
  int window = 7;          ///< keyframes in one solve [-]
  int max_iterations = 5;  ///< Levenberg-Marquardt iterations per frame [-]
  /// Solver wall-time limit per frame [s]. 10 s: in effect off, so that a run does not depend on
  /// the machine's load; max_iterations bounds the work instead.
  double max_solve_time = 10.0;
  double pixel_sigma = 0.7;    ///< feature position std [px]
  double huber_px = 1.5;       ///< Huber threshold on the reprojection error [px]
  double outlier_px = 6.0;     ///< reprojection error that drops an observation [px]
  int min_tracked = 12;        ///< fewer usable features: vision lost (IMU and legs only)
  double min_disparity = 1.0;  ///< smallest disparity that initialises a landmark [px]
  /// Furthest leg measurement from a keyframe stamp [s]. 0.07: the controller averages the legs
  /// over the vio.leg_velocity_period (0.1 s) that ends at the instant the buses last read all
  /// feet, up to one bus period (0.02 s at 50 Hz) before the frame, and stamps the middle: 0.05
  /// to 0.07 s before the frame. (0.06 before the feet were aligned to the buses' instants,
  /// when the period ended at the frame's tick; at 0.03 no leg factor ever reached a keyframe.)
  double leg_max_gap = 0.07;
  /// Huber threshold on the leg velocity factor, in multiples of its std [-]; 0: squared loss.
  /// 1.345: Huber's constant, 95 % efficiency at the normal distribution (Huber 1964; Holland &
  /// Welsch 1977), not fitted. The legs' error has heavy tails: a foot slipping in grass or on
  /// a block edge, which the stance and load checks do not see (docs/vio.md "Slip").
  double leg_huber = 1.345;
  /// Random walk density of the legs' velocity bias b_L [m/s/sqrt(s)] (factors.h,
  /// LegVelocityFactor); 0: no bias state (the legs unbiased). The bias is what slipping feet
  /// would add to the legs' reading; vision observes it, and through a blind spell it is held
  /// (the walk runs only over frames that see). 0 (chosen, session 21): since the legs count
  /// only while their feet carry the robot (vio.leg_min_support), their mean bias on the
  /// calibration courses is at most 0.005 m/s (blocks; flat 0.0001; scripts/measure-leg-sigma),
  /// about what the window can learn from 6 s of seeing with a 0.018 m/s std correlated over a
  /// stride, so the state adds about as much error as it removes; with it on, both test courses
  /// drifted more (docs/vio.md "The legs' bias", measured in session 20). 0.002 is the walk
  /// the state was designed with (the largest calibration bias within about 6 s of seeing;
  /// on the synthetic sequence with legs 0.03 m/s over: 0.091 m error after 5 s blind against
  /// 0.219 m without the state).
  double leg_bias_walk = 0.0;
  /// Prior std of the legs' initial bias [m/s]: the largest mean bias on the calibration
  /// courses (0.005 m/s, blocks; flat 0.0001).
  double init_leg_bias_sigma = 0.005;
  /// The IMU's full scale (3DM-GX3-25 data sheet: +-5 g, +-300 deg/s) [m/s^2], [rad/s]. A
  /// sample at it is saturated: the IMU is not used to carry a keyframe's velocity to the
  /// legs' instant across it (the walking robot's foot impacts reach 5 g in the 10 ms average).
  double accel_range = 5.0 * kGravity;
  double gyro_range = DegToRad(300.0);
  /// A saturated sample's unknown excess, as a std per axis in full scales [-]: its error in
  /// the preintegration's covariance, so that the window does not take the clipped value for
  /// the truth (chosen: an impact's 10 ms average lies beyond the scale by up to about one more
  /// full scale; 61 m/s^2 in norm at the testbed's worst stumble against the 49 m/s^2 range).
  double clip_sigma = 1.0;
  double init_position_sigma = 1e-3;   ///< prior std of the initial position [m]
  double init_rotation_sigma = 1e-3;   ///< prior std of the initial attitude [rad]
  double init_velocity_sigma = 0.05;   ///< prior std of the initial velocity [m/s]
  double init_gyro_bias_sigma = 0.01;  ///< prior std of the initial gyro bias [rad/s]
  double init_accel_bias_sigma = 0.1;  ///< prior std of the initial accel bias [m/s^2]
  /// The window and the legs disagree when the newest keyframe's velocity (carried to the
  /// legs' instant, with the legs' bias) differs from the legs' by more than this [m/s]; 0: no
  /// check. 0.16: the 99.9 % bound of a 3-dof chi-square (4.03 stds) at the largest RMS error
  /// of the legs on the calibration courses (0.040 m/s, blocks; scripts/measure-leg-sigma).
  /// On six testbed and grass runs that finished (session 18) the whitened disagreement had
  /// p99 9-17 stds of 0.018 m/s and never stayed above 0.16 m/s for more than two frames.
  double leg_disagreement = 0.16;
  /// Disagreeing on every keyframe with a leg factor for this long declares the window
  /// diverged [s]: longer than one stride at the slowest stride frequency (0.6 Hz, Table 2:
  /// 1.67 s), so that no foot slipping within one stance can trigger it.
  double leg_disagreement_time = 2.0;
  double max_speed = 5.0;       ///< speed that declares divergence [m/s]
  double max_gyro_bias = 0.2;   ///< gyro bias norm that declares divergence [rad/s]
  double max_accel_bias = 2.0;  ///< accel bias norm that declares divergence [m/s^2]
  /// IMU position in B [m] (axes along B). Not a config key: the controller sets it from the
  /// robot model (the IMU sits on the camera mount, model/camera.h).
  std::array<double, 3> p_BI = {0.0, 0.0, 0.0};
  ImuNoise imu;  ///< IMU noise densities

  /// Field list (config loading, printing, range checks).
  template <class V>
  void VisitFields(V& v) {
    v.Field("window", window, {"-", {2, 30}, "keyframes per solve (older ones marginalised)"});
    v.Field("max_iterations", max_iterations, {"-", {1, 100}, "solver iterations per frame"});
    v.Field("max_solve_time", max_solve_time,
            {"s", {1e-4, 100.0}, "solver wall-time limit per frame"});
    v.Field("pixel_sigma", pixel_sigma, {"px", {0.05, 10.0}, "feature position std"});
    v.Field("huber_px", huber_px, {"px", {0.1, 50.0}, "Huber threshold on reprojection error"});
    v.Field("outlier_px", outlier_px, {"px", {0.5, 100.0}, "error that drops an observation"});
    v.Field("min_tracked", min_tracked, {"-", {3, 1000}, "fewer usable features: vision lost"});
    v.Field("min_disparity", min_disparity, {"px", {0.1, 100.0}, "disparity to triangulate"});
    v.Field("leg_max_gap", leg_max_gap,
            {"s",
             {0.0, 1.0},
             "leg measurement to keyframe gap: leg_velocity_period / 2 + one bus period "
             "(sensors.joints.rate 50 Hz)"});
    v.Field(
        "leg_huber", leg_huber,
        {"-", {0.0, 100.0}, "Huber threshold on the leg factor in stds (0: squared; Huber 1964)"});
    v.Field("leg_bias_walk", leg_bias_walk,
            {"m/s/sqrt(s)",
             {0.0, 1.0},
             "random walk of the legs' velocity bias while seeing (0: none, chosen: the legs' "
             "calibration bias is within what the state can learn; docs/vio.md)"});
    v.Field(
        "init_leg_bias_sigma", init_leg_bias_sigma,
        {"m/s", {1e-9, 1.0}, "initial leg bias std (the calibration courses' largest mean bias)"});
    v.Field("accel_range", accel_range,
            {"m/s^2", {1.0, 1000.0}, "accelerometer full scale (3DM-GX3-25: 5 g)"});
    v.Field("gyro_range", gyro_range,
            {"rad/s", {0.1, 100.0}, "gyro full scale (3DM-GX3-25: 300 deg/s)"});
    v.Field("clip_sigma", clip_sigma,
            {"-",
             {0.0, 100.0},
             "std of a saturated sample's unknown excess, in full scales (0: none; chosen)"});
    v.Field("init_position_sigma", init_position_sigma,
            {"m", {1e-9, 10.0}, "initial position std"});
    v.Field("init_rotation_sigma", init_rotation_sigma,
            {"rad", {1e-9, 3.0}, "initial attitude std"});
    v.Field("init_velocity_sigma", init_velocity_sigma,
            {"m/s", {1e-9, 10.0}, "initial velocity std"});
    v.Field("init_gyro_bias_sigma", init_gyro_bias_sigma,
            {"rad/s", {1e-9, 1.0}, "initial gyro bias std"});
    v.Field("init_accel_bias_sigma", init_accel_bias_sigma,
            {"m/s^2", {1e-9, 10.0}, "initial accel bias std"});
    v.Field("leg_disagreement", leg_disagreement,
            {"m/s",
             {0.0, 10.0},
             "window vs legs velocity difference that counts as disagreement (0: no check; "
             "chi-square 99.9 % at the calibration courses' worst leg RMS)"});
    v.Field("leg_disagreement_time", leg_disagreement_time,
            {"s", {0.01, 60.0}, "disagreeing this long: diverged (one stride at 0.6 Hz)"});
    v.Field("max_speed", max_speed, {"m/s", {0.1, 100.0}, "speed that declares divergence"});
    v.Field("max_gyro_bias", max_gyro_bias, {"rad/s", {1e-3, 10.0}, "gyro bias divergence bound"});
    v.Field("max_accel_bias", max_accel_bias,
            {"m/s^2", {1e-3, 50.0}, "accel bias divergence bound"});
    v.Section("imu", imu, "IMU noise densities (3DM-GX3-25 data sheet)");
  }
};

/// What moves the navigation pose between two camera-rate fixes (stack/vio_feed.h).
enum class BetweenFrames : std::uint8_t {
  kImu = 0,   ///< the window's velocity at its last fix, carried on by the IMU's samples
  kLegs = 1,  ///< the leg-inertial odometry's displacement (an ablation)
};
/// Names of BetweenFrames in config files (index = enumerator).
inline constexpr std::array<const char*, 2> kBetweenFramesNames = {"imu", "legs"};

/// Settings of the odometry as a whole (YAML section "vio").
struct VioConfig {
  FeatureTrackerConfig tracker;  ///< front end
  EstimatorConfig estimator;     ///< sliding window
  /// Std of the stance legs' body velocity per axis [m/s]. Measured (scripts/measure-leg-sigma):
  /// the RMS error of the velocity the feed queues against the simulator's body velocity,
  /// over both horizontal axes, pooled over one run of each calibration course
  /// (scenarios/calibration/*.yaml, seed 1): 0.018 (flat 0.0045, blocks 0.040; docs/vio.md,
  /// "The legs' weight"). Before the feet were aligned to the buses' instants
  /// (estimation/bus_aligned_feet.h) it was 0.020, measured on the flat course alone, most of
  /// it the stagger's bias; before that an estimate, 0.05.
  double leg_velocity_sigma = 0.018;
  /// The stance legs' velocity is averaged over this long before it enters the window [s].
  double leg_velocity_period = 0.1;
  /// Least share of the robot's weight the loaded stance feet carry, on average over a
  /// leg_velocity_period, for the legs' velocity to be a measurement [-]; 0: no check. The leg
  /// odometry takes the body to move over static stance feet; where those feet carry little of
  /// the weight, it rests on contacts the odometry does not model (a swing foot landing early,
  /// legs caught in stems) and the lightly loaded feet slide. Chosen, not fitted: a majority of
  /// the weight (docs/vio.md, "The legs' weight on the ground").
  double leg_min_support = 0.5;
  /// Blind (or without frames) longer than this, the odometry counts as lost [s]. Chosen so the
  /// legs and IMU alone stay inside the path follower's 1 m circle of acceptance: 5 % drift at
  /// 0.3 m/s is 0.9 m after 60 s.
  double max_blind_time = 60.0;
  /// No frame that tracked for this long counts as blind, frames or not [s]. Chosen: five
  /// periods of the 5 Hz camera, as controller.camera_timeout.
  double blind_after = 1.0;
  /// Time constant with which a camera-rate fix glides into the control-rate pose [s]
  /// (estimation/odometry_anchor.h). Chosen: two and a half 5 Hz frame periods, so the path
  /// follower sees no steps.
  double correction_time = 0.5;
  /// Whether a frame with too few features (the window ran on the IMU and the legs alone)
  /// still corrects the navigation pose. Off: through a blind spell the legs carry the pose,
  /// and the next frame that tracks is linked to where they brought it (an ablation). On
  /// (chosen): on the grass course the robot stalls in the grass while its legs keep stepping,
  /// and legs alone then run metres ahead of the truth (docs/vio.md).
  bool correct_when_blind = true;
  /// At the start the robot stands at least this long before it walks, so that the window
  /// learns the gyro's bias at rest, where its camera sees a still scene [s]
  /// (controller.startup_time is the least stand in every mode). A bias error b turns the yaw
  /// by b per second wherever the camera goes blind: 1 deg over the 60 s blind bound
  /// (max_blind_time) is 0.29 mrad/s. Chosen from a measurement on a calibration course
  /// (scenarios/calibration/flat.yaml, seeds 1-10, a 15 s stand, the bias against the gyro's
  /// integration over the true attitude; docs/vio.md, "The stand"): the window's yaw-rate bias
  /// error was at most 1.56 mrad/s after 1 s, 0.48 after 5 s and 0.29 after 8 s, as the
  /// 3DM-GX3-25's angle random walk (0.03 deg/s/sqrt(Hz)) allows: 0.52 mrad/s/sqrt(T).
  double stand_time = 8.0;
  /// What carries the navigation pose from one fix to the next. imu (chosen): the window's
  /// velocity at its fix, integrated on with the IMU's bias-corrected samples, as OKVIS's
  /// implementation (Leutenegger et al. 2015) publishes IMU-rate states between frames; over a
  /// 0.2 s frame period its error is about the window's velocity error times the period.
  /// legs: the leg-inertial odometry's displacement, which runs ahead wherever the feet slide
  /// (a robot stalled on a block while it keeps stepping), and the fix's glide then trails by
  /// that rate times correction_time (docs/vio.md, "Between frames"). Without a fix within
  /// blind_after, or after a restart, the legs carry the pose in either case.
  BetweenFrames between_frames = BetweenFrames::kImu;
  /// A diverged window is started again from the navigation pose (stack/vio_feed.h) unless it
  /// diverged within this long of its last start; then the odometry is lost [s]; 0: never
  /// restarted (a divergence is lost). Chosen: five times leg_disagreement_time: a window that
  /// cannot stay consistent for 10 s is broken, not unlucky.
  double restart_interval = 10.0;

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    v.Section("tracker", tracker, "feature front end: KLT tracks, stereo matches, outliers");
    v.Section("estimator", estimator, "sliding-window estimator (Ceres), IMU and leg factors");
    v.Field("leg_velocity_sigma", leg_velocity_sigma,
            {"m/s",
             {0.001, 10.0},
             "std of the stance legs' body velocity per axis (measured: "
             "scripts/measure-leg-sigma, RMS over the calibration courses)"});
    v.Field("leg_velocity_period", leg_velocity_period,
            {"s", {0.01, 1.0}, "stance velocity averaged over this long (chosen)"});
    v.Field("leg_min_support", leg_min_support,
            {"-",
             {0.0, 1.0},
             "least share of the weight on the loaded stance feet over a period for the "
             "legs' velocity to count (0: no check; chosen: a majority)"});
    v.Field("max_blind_time", max_blind_time,
            {"s", {0.1, 3600.0}, "blind or without frames this long: odometry lost (chosen)"});
    v.Field("blind_after", blind_after,
            {"s", {0.01, 60.0}, "no tracking frame this long: blind (chosen)"});
    v.Field("correction_time", correction_time,
            {"s", {0.001, 60.0}, "time constant of a fix gliding into the pose (chosen)"});
    v.Field("correct_when_blind", correct_when_blind,
            {"-", {}, "frames with too few features correct the pose (chosen)"});
    v.Field("stand_time", stand_time,
            {"s",
             {0.0, 120.0},
             "stand at least this long at the start, for the window to learn the gyro's bias "
             "at rest (chosen: measured on a calibration course)"});
    v.Enum("between_frames", between_frames, kBetweenFramesNames,
           "what moves the navigation pose between fixes: imu (the window's velocity carried "
           "on by the IMU, chosen) or legs (the leg-inertial displacement)");
    v.Field("restart_interval", restart_interval,
            {"s",
             {0.0, 3600.0},
             "a divergence restarts the window unless within this long of its last start "
             "(0: never; chosen)"});
  }
};

/// Health of the odometry (visual_inertial_odometry.h): tracking; blind (too few features, on
/// the IMU and the legs alone); lost (diverged and not restarted, never started, or blind
/// beyond max_blind_time).
enum class VioHealth : std::uint8_t { kTracking = 0, kBlind = 1, kLost = 2 };

}  // namespace weaver::vio
