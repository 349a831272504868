#pragma once
/// Configuration of the simulated robot: physics, servo bus, sensors, power and the fall rule.
/// YAML section "sim" with sub-sections "physics", "sensors", "power" and "fall".

#include <array>
#include <cmath>

#include "weaver/common/angles.h"
#include "weaver/common/config.h"

namespace weaver::sim {

/// MuJoCo's friction cone (option "cone").
enum class FrictionCone {
  /// Coulomb's cone itself, |f_t| <= mu f_n in every tangent direction.
  kElliptic = 0,
  /// MuJoCo's pyramid with edges n +- mu t1, n +- mu t2: |f_t1| + |f_t2| <= mu f_n, which
  /// allows only mu / sqrt(2) along the diagonals of the contact frame. About 30 % faster
  /// (../shared/notes/simulation.md).
  kPyramidal = 1,
};
/// Names of FrictionCone in config files (index = enumerator).
inline constexpr std::array<const char*, 2> kFrictionConeNames = {"elliptic", "pyramidal"};

/// Sleeping of loose stones at rest (sim/stone_sleep.h): MuJoCo 2.2.2 has no deactivation, so
/// a stone lying still far from the robot would cost its heightfield contacts on every step.
struct StoneSleepConfig {
  bool enabled = true;  ///< stones at rest with nothing near them sleep
  /// Linear speed below which a stone counts as at rest [m/s] (chosen: a tenth of the slowest
  /// stance foot's walking speed; a stone creeping on MuJoCo's soft contacts stays below it).
  double speed = 0.01;
  /// Angular speed below which a stone counts as at rest [rad/s] (chosen: a 2 cm stone rolling
  /// this fast moves 4 mm/s).
  double angular_speed = 0.2;
  /// Time at rest before a stone may sleep [s] (chosen: half a tripod step at 1 Hz).
  double time = 0.5;
  /// Added to the bounding radii when deciding what is near a stone [m] (chosen: covers 5 m/s
  /// over one 10 ms control period, more than a swinging foot or a kicked stone moves).
  double wake_margin = 0.05;

  template <class V>
  void VisitFields(V& v) {
    v.Field("enabled", enabled, {"-", {}, "stones at rest with nothing near them sleep"});
    v.Field("speed", speed,
            {"m/s", {0.0, 1.0}, "linear speed below which a stone is at rest (chosen)"});
    v.Field("angular_speed", angular_speed,
            {"rad/s", {0.0, 10.0}, "angular speed below which a stone is at rest (chosen)"});
    v.Field("time", time, {"s", {0.0, 100.0}, "time at rest before a stone may sleep (chosen)"});
    v.Field("wake_margin", wake_margin,
            {"m",
             {0.0, 1.0},
             "added to the bounding radii when deciding what is near a stone (chosen)"});
  }
};

/// MuJoCo physics settings (../shared/notes/simulation.md: Euler and the Newton solver give the
/// best throughput with a stable stance).
struct PhysicsConfig {
  double timestep = 0.002;         ///< physics step [s]
  double control_rate = 100.0;     ///< controller tick; servo goals held between ticks [Hz]
  int solver_iterations = 50;      ///< Newton iterations (uses 1-3 in practice)
  double solver_tolerance = 1e-8;  ///< Newton solver tolerance [-]
  /// MuJoCo's no-slip post-solver iterations (0: off). MuJoCo's soft contacts let a loaded foot
  /// creep under a tangential load well inside the friction cone; the no-slip pass removes
  /// that creep (MuJoCo documentation, "noslip_iterations"). Off by default: every published
  /// result was measured without it (docs/results.md, issue 12).
  int noslip_iterations = 0;
  /// The friction cone. Elliptic by default: the pyramid's mu / sqrt(2) on the diagonals is
  /// 0.57 for concrete's 0.8 (scenario.cc), below the tan 30 deg = 0.58 a foot needs to stand on
  /// the 30 deg ramp, so with it the slopes course measured the cone, not the robot (issue 12).
  /// Campaigns before 2026-12-17 ran on the pyramid (docs/results.md says which).
  FrictionCone friction_cone = FrictionCone::kElliptic;
  double foot_friction = 1.0;      ///< rubber foot sliding friction where no segment sets one [-]
  int max_contacts = 600;          ///< MuJoCo nconmax; a full list is a warning and fails the run
  int max_constraint_rows = 2400;  ///< MuJoCo njmax; mjData holds 12 njmax^2 bytes
  std::array<double, 2> start_xy = {0.5, 0.0};  ///< start position of the body in W [m]
  double start_yaw = 0.0;                       ///< start heading in W [rad]
  double start_clearance = 0.003;  ///< feet start this far above the highest ground below them [m]
  StoneSleepConfig stone_sleep;    ///< loose stones at rest sleep (sim/stone_sleep.h)

  template <class V>
  void VisitFields(V& v) {
    v.Field("timestep", timestep, {"s", {1e-4, 0.01}, "physics step (Euler integrator)"});
    v.Field("control_rate", control_rate,
            {"Hz", {1.0, 1000.0}, "controller tick; a multiple of the physics step"});
    v.Field("solver_iterations", solver_iterations, {"-", {1, 1000}, "Newton solver iterations"});
    v.Field("solver_tolerance", solver_tolerance, {"-", {0.0, 1e-2}, "Newton solver tolerance"});
    v.Field("noslip_iterations", noslip_iterations,
            {"-", {0, 1000}, "MuJoCo no-slip post-solver iterations (removes contact creep)"});
    v.Enum("friction_cone", friction_cone, kFrictionConeNames,
           "elliptic (Coulomb's cone) or pyramidal (mu / sqrt 2 on its diagonals, faster)");
    v.Field("foot_friction", foot_friction,
            {"-", {0.0, 5.0}, "foot friction where no terrain segment sets one"});
    v.Field("max_contacts", max_contacts, {"-", {10, 100000}, "contact list size (nconmax)"});
    v.Field("max_constraint_rows", max_constraint_rows,
            {"-", {40, 400000}, "constraint rows (njmax)"});
    v.Field("start_xy", start_xy, {"m", {-100.0, 100.0}, "start position of the body in W"});
    v.Field("start_yaw", start_yaw, {"rad", {-3.15, 3.15}, "start heading in W"});
    v.Field("start_clearance", start_clearance,
            {"m", {0.0, 0.1}, "initial gap between feet and ground"});
    v.Section("stone_sleep", stone_sleep, "loose stones at rest sleep (sim/stone_sleep.h)");
  }
  void Check(ConfigProblems& problems) const {
    const double ratio = 1.0 / (control_rate * timestep);
    if (std::lround(ratio) < 1 || std::abs(ratio - static_cast<double>(std::lround(ratio))) > 1e-6)
      problems.Add("control_rate", "control period must be a whole number of physics steps");
  }
};

/// Standard gravity, the unit g of the IMU's data sheet and of its accelerometer [m/s^2].
inline constexpr double kStandardGravity = 9.80665;

/// IMU model: a Microstrain 3DM-GX3-25 (Table 1: 100 Hz) on the camera mount, axes along B.
/// Sources: "3DM-GX3-25 data sheet (LORD MicroStrain, 8400-0033)" for the sensor figures
/// (per axis; a "+/-" initial-bias figure is taken as a 1-sigma value); the figures were not
/// re-read from the data sheet here, they are the values commonly quoted for it. The
/// attitude filter's settings are chosen (sensors.h, UpdateAttitude).
struct ImuConfig {
  double rate = 100.0;  ///< output rate of every channel [Hz] (Table 1)
  /// Gyro angular random walk: white-noise density, 0.03 deg/s/sqrt(Hz) [rad/s/sqrt(Hz)].
  double gyro_noise_density = DegToRad(0.03);
  /// Gyro turn-on bias, 1-sigma per axis, drawn once per run: 0.25 deg/s [rad/s].
  double gyro_bias_initial = DegToRad(0.25);
  /// Gyro in-run bias stability (Allan deviation floor): 18 deg/h [rad/s].
  double gyro_bias_stability = DegToRad(18.0) / 3600.0;
  /// Gyro measurement range: +/- 300 deg/s; readings saturate there [rad/s].
  double gyro_range = DegToRad(300.0);
  /// Accelerometer velocity random walk: 80 ug/sqrt(Hz) [m/s^2/sqrt(Hz)].
  double accel_noise_density = 80e-6 * kStandardGravity;
  /// Accelerometer turn-on bias, 1-sigma per axis: 0.002 g [m/s^2].
  double accel_bias_initial = 0.002 * kStandardGravity;
  /// Accelerometer in-run bias stability: 0.04 mg [m/s^2].
  double accel_bias_stability = 0.04e-3 * kStandardGravity;
  /// Accelerometer measurement range: +/- 5 g; readings saturate there [m/s^2].
  double accel_range = 5.0 * kStandardGravity;
  /// Correlation time of the in-run bias wander (first-order Gauss-Markov) [s]. Chosen: the
  /// data sheet gives no Allan curve; 100 s puts the model's Allan floor at 190 s, in the
  /// 10-1000 s span where MEMS gyros of this class reach theirs.
  double bias_correlation_time = 100.0;
  /// Time constant of the attitude filter's roll/pitch pull towards the accelerometer's
  /// gravity direction [s]. Chosen: the turn-on gyro bias b leaves a static tilt error of
  /// b tau (0.25 deg at 1 sigma, within the data sheet's +/-0.5 deg static accuracy), while
  /// walking accelerations at the ~1 Hz step rate are attenuated about six-fold.
  double tilt_time_constant = 1.0;
  /// Time constant of the low-pass on the specific force that the tilt pull uses [s].
  /// Chosen: foot impacts in the simulated walk reach a few g for a sample or two; 0.2 s
  /// averages them before they pass into the attitude, where the supervisor's gyro-vs-
  /// attitude check (controller.gyro_bias_limit) would read them as gyro faults.
  double accel_filter_time_constant = 0.2;

  template <class V>
  void VisitFields(V& v) {
    v.Field("rate", rate, {"Hz", {1.0, 1000.0}, "IMU output rate (Table 1: 100 Hz)"});
    v.Field(
        "gyro_noise_density", gyro_noise_density,
        {"rad/s/sqrt(Hz)", {0.0, 0.1}, "gyro white noise density (3DM-GX3-25: 0.03 deg/s/rtHz)"});
    v.Field("gyro_bias_initial", gyro_bias_initial,
            {"rad/s", {0.0, 1.0}, "gyro turn-on bias std per axis (3DM-GX3-25: 0.25 deg/s)"});
    v.Field("gyro_bias_stability", gyro_bias_stability,
            {"rad/s", {0.0, 0.1}, "gyro in-run bias stability (3DM-GX3-25: 18 deg/h)"});
    v.Field("gyro_range", gyro_range,
            {"rad/s", {0.1, 100.0}, "gyro saturation (3DM-GX3-25: 300 deg/s)"});
    v.Field("accel_noise_density", accel_noise_density,
            {"m/s^2/sqrt(Hz)",
             {0.0, 1.0},
             "accelerometer white noise density (3DM-GX3-25: 80 ug/rtHz)"});
    v.Field("accel_bias_initial", accel_bias_initial,
            {"m/s^2", {0.0, 10.0}, "accelerometer turn-on bias std per axis (3DM-GX3-25: 2 mg)"});
    v.Field("accel_bias_stability", accel_bias_stability,
            {"m/s^2", {0.0, 1.0}, "accelerometer in-run bias stability (3DM-GX3-25: 0.04 mg)"});
    v.Field("accel_range", accel_range,
            {"m/s^2", {1.0, 1000.0}, "accelerometer saturation (3DM-GX3-25: 5 g)"});
    v.Field("bias_correlation_time", bias_correlation_time,
            {"s", {1.0, 1e6}, "correlation time of the in-run bias wander (chosen)"});
    v.Field("tilt_time_constant", tilt_time_constant,
            {"s", {0.01, 1000.0}, "attitude filter: roll/pitch pull towards gravity (chosen)"});
    v.Field("accel_filter_time_constant", accel_filter_time_constant,
            {"s", {0.0, 100.0}, "attitude filter: low-pass of the specific force (chosen)"});
  }
};

/// Servo bus readings (sec 3.1: two buses, 50 Hz in total). Legs 1-3 on bus 1, 4-6 on bus 2;
/// bus 2 is read half a period after bus 1.
struct JointSensorConfig {
  double rate = 50.0;           ///< read rate of every joint [Hz]
  int counts_per_rev = 4096;    ///< encoder resolution [counts/rev]
  double current_noise = 0.02;  ///< current reading noise std [A] (chosen)
  /// Delay from a bus cycle's goal write to the servos applying it [s]: a 15-servo sync write
  /// (53 bytes) at 1 Mbps takes 0.53 ms, plus the factory return delay of 0.5 ms (e-manual,
  /// Return Delay Time 250 x 2 us); the bus baud rate of Weaver is not published (chosen).
  double goal_latency = 0.001;

  template <class V>
  void VisitFields(V& v) {
    v.Field("rate", rate,
            {"Hz", {1.0, 1000.0}, "joint read and goal write rate per bus (sec 3.1: 50 Hz)"});
    v.Field("goal_latency", goal_latency,
            {"s", {0.0, 0.1}, "goal write to servo action delay (sync write at 1 Mbps)"});
    v.Field("counts_per_rev", counts_per_rev, {"counts", {16, 1 << 20}, "encoder resolution"});
    v.Field("current_noise", current_noise, {"A", {0.0, 5.0}, "joint current noise std"});
  }
};

/// On-board voltage and current sensor (Table 1: 20 Hz). A reading is the mean over its period.
struct PowerSensorConfig {
  double rate = 20.0;           ///< [Hz]
  double voltage_noise = 0.02;  ///< [V] (chosen)
  double current_noise = 0.02;  ///< [A] (chosen)

  template <class V>
  void VisitFields(V& v) {
    v.Field("rate", rate, {"Hz", {1.0, 1000.0}, "supply voltage/current rate (Table 1: 20 Hz)"});
    v.Field("voltage_noise", voltage_noise, {"V", {0.0, 5.0}, "voltage reading noise std"});
    v.Field("current_noise", current_noise, {"A", {0.0, 5.0}, "current reading noise std"});
  }
};

/// All sensors. The ground-truth pose (total station, sec 5.1: 4 Hz) is noise-free.
struct SensorsConfig {
  ImuConfig imu;
  JointSensorConfig joints;
  PowerSensorConfig power;
  double ground_truth_rate = 4.0;  ///< [Hz]

  template <class V>
  void VisitFields(V& v) {
    v.Section("imu", imu, "inertial measurement unit");
    v.Section("joints", joints, "servo bus: encoders and currents");
    v.Section("power", power, "supply voltage and current sensor");
    v.Field("ground_truth_rate", ground_truth_rate,
            {"Hz", {0.1, 1000.0}, "ground-truth pose rate (sec 5.1: 4 Hz)"});
  }
};

/// Sensors and network gear drawing from the battery beside the PCs and the servos.
struct PeripheralsConfig {
  int cameras = 2;            ///< Point Grey Grasshopper3 (Table 1) [-]
  double camera_power = 4.5;  ///< per camera [W] (Grasshopper3 U3 technical reference: < 4.5 W)
  double imu_power = 0.4;     ///< Microstrain 3DM-GX3-25 [W] (data sheet: 80 mA at 5 V)
  int bus_adapters = 2;       ///< USB to Dynamixel adapters, one per servo bus (sec 3.1) [-]
  double bus_adapter_power = 0.5;     ///< per adapter [W] (estimate: no published figure)
  double network_switch_power = 2.0;  ///< Gigabit switch between the PCs (sec 3.1) [W] (estimate)

  template <class V>
  void VisitFields(V& v) {
    v.Field("cameras", cameras, {"-", {0, 8}, "stereo cameras (Table 1: 2 Grasshopper3)"});
    v.Field("camera_power", camera_power,
            {"W", {0.0, 50.0}, "per camera (Grasshopper3 U3 reference: < 4.5 W)"});
    v.Field("imu_power", imu_power,
            {"W", {0.0, 20.0}, "IMU (3DM-GX3-25 data sheet: 80 mA at 5 V)"});
    v.Field("bus_adapters", bus_adapters, {"-", {0, 8}, "USB to servo bus adapters (two buses)"});
    v.Field("bus_adapter_power", bus_adapter_power,
            {"W", {0.0, 20.0}, "per bus adapter (estimate, no published figure)"});
    v.Field("network_switch_power", network_switch_power,
            {"W", {0.0, 50.0}, "Gigabit switch between the PCs (estimate)"});
  }
  /// Sum of the peripherals [W].
  double total() const {
    return static_cast<double>(cameras) * camera_power + imu_power +
           static_cast<double>(bus_adapters) * bus_adapter_power + network_switch_power;
  }
};

/// Electrical power model (sec 5.4): computers and peripherals from the battery, the servos
/// through a DC-DC regulator.
struct PowerConfig {
  double battery_voltage = 25.9;      ///< 7-cell LiPo (Table 1), held constant [V]
  int computers = 2;                  ///< on-board PCs (Table 1) [-]
  double computer_power = 50.0;       ///< per PC (sec 5.4: about 50 W) [W]
  double servo_bus_voltage = 12.0;    ///< regulated servo supply (MX rated voltage, e-manual) [V]
  double regulator_efficiency = 0.9;  ///< battery-to-servo-bus DC-DC efficiency (chosen) [-]
  PeripheralsConfig peripherals;

  template <class V>
  void VisitFields(V& v) {
    v.Field("battery_voltage", battery_voltage,
            {"V", {1.0, 100.0}, "battery voltage (Table 1: 25.9 V)"});
    v.Field("computers", computers, {"-", {0, 8}, "number of on-board PCs"});
    v.Field("computer_power", computer_power,
            {"W", {0.0, 500.0}, "power of one PC (sec 5.4: ~50 W)"});
    v.Field("servo_bus_voltage", servo_bus_voltage,
            {"V", {1.0, 48.0}, "servo supply; scales stall torque, current and no-load speed"});
    v.Field("regulator_efficiency", regulator_efficiency,
            {"-", {0.1, 1.0}, "battery to servo bus efficiency (chosen)"});
    v.Section("peripherals", peripherals, "cameras, IMU, bus adapters, network switch");
  }
};

/// When a run counts as fallen.
struct FallConfig {
  double max_tilt = 1.0;          ///< angle between z_B and z_W [rad]
  double min_body_height = 0.05;  ///< body origin above the ground under the feet [m]

  template <class V>
  void VisitFields(V& v) {
    v.Field("max_tilt", max_tilt,
            {"rad", {0.05, 3.15}, "tilt of z_B from vertical that counts as a fall"});
    v.Field("min_body_height", min_body_height,
            {"m", {0.0, 0.5}, "body origin height above ground that counts as a fall"});
  }
};

/// The simulated robot (YAML section "sim").
struct SimConfig {
  PhysicsConfig physics;
  SensorsConfig sensors;
  PowerConfig power;
  FallConfig fall;

  template <class V>
  void VisitFields(V& v) {
    v.Section("physics", physics, "MuJoCo settings");
    v.Section("sensors", sensors, "sensor rates and noise");
    v.Section("power", power, "electrical power model");
    v.Section("fall", fall, "fall detection");
  }
};

}  // namespace weaver::sim
