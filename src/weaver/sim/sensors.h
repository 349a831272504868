#pragma once
/// What the controller reads from the simulated robot, sampled at each sensor's own rate with
/// seeded noise. Every group carries the time of its last update and an update count so that
/// the controller can detect stale data.

#include <array>
#include <cstdint>
#include <limits>
#include <random>

#include "weaver/common/angles.h"
#include "weaver/common/types.h"
#include "weaver/model/leg_id.h"
#include "weaver/model/robot_model.h"
#include "weaver/sim/sim_config.h"
#include "weaver/stack/measurements.h"

namespace weaver::sim {

/// Timestamp of a reading that was never updated [s].
inline constexpr double kNeverUpdated = -std::numeric_limits<double>::infinity();

/// Servo bus of a leg (sec 3.1: two buses), as the robot interface defines it.
using stack::BusOf;

/// IMU output, in the IMU frame I (axes along B, on the camera mount), as the 3DM-GX3-25
/// gives it: raw angular rate and specific force, and the attitude of its on-board filter
/// (UpdateAttitude), which sees only those raw samples.
struct ImuReading {
  /// On-board attitude estimate of I in W: roll and pitch held to gravity, yaw drifting.
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();
  RollPitchYaw rpy;                ///< the same attitude as roll, pitch, yaw [rad]
  Vec3 omega_WI_I = Vec3::Zero();  ///< angular rate, incl. bias and noise [rad/s]
  Vec3 f_I = Vec3::Zero();  ///< specific force (acceleration minus gravity), incl. bias [m/s^2]
  double stamp = kNeverUpdated;  ///< [s]
  /// The raw channels are averages over the output period ending at the stamp,
  /// (stamp - period, stamp] [s].
  double period = 0.0;
  std::int64_t count = 0;  ///< number of updates so far
};

/// State of the on-board attitude filter (UpdateAttitude).
struct AttitudeFilter {
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();  ///< attitude estimate of I in W
  Vec3 f_bar_I = Vec3::Zero();  ///< low-passed specific force, in the current I [m/s^2]
};

/// One step of the 3DM-GX3-25's on-board attitude filter as modelled here: a complementary
/// filter on SO(3), driven by the raw samples only. With the body-frame step
/// R_h = Exp(h omega_WI_I):
///   q_WI  <- q_WI R_h                                   (gyro, bias included)
///   f_bar <- (1 - c) R_h^T f_bar + c f_I,  c = min(1, h / accel_filter_time_constant)
///   q_WI  <- q_WI Exp(delta_I),  delta_I = a (f_bar / g0) x z_I,  z_I = R_WI^T e_z,
///                                a = min(1, h / tilt_time_constant)
/// f_bar is kept in the current I (carried along by R_h), so a pure rotation does not disturb
/// it. At rest |delta_I| = a sin(tilt): the tilt decays with time constant tilt_time_constant,
/// and a gyro bias b leaves the steady tilt error tau |b_horizontal|. delta_I is orthogonal to
/// z_I, so yaw is never corrected. The pull is linear in f (scaled by g0, not |f|) and there
/// is no acceleration gate: in the simulated walk, per-sample normalising, or skipping samples
/// with | |f| - g | > 0.1 g or 0.3 g, each biased pitch by 1-1.7 deg (the skipped samples are
/// correlated with the step phase), while the linear pull averages the accelerations out and
/// fades by itself in free fall. Approximation (labelled): the device corrects yaw with its
/// magnetometer; indoors and beside servo motors that field is unreliable, so yaw here
/// integrates the gyro alone and drifts with its bias. h [s], omega_WI_I [rad/s], f_I [m/s^2].
void UpdateAttitude(const Vec3& omega_WI_I, const Vec3& f_I, double h, const ImuConfig& config,
                    AttitudeFilter* filter);

/// Servo bus output: positions, currents and the torque estimate of sec 3.1.
struct JointReading {
  std::array<double, kNumJoints> q{};        ///< quantised joint positions [rad]
  std::array<double, kNumJoints> current{};  ///< signed motor currents [A]
  std::array<double, kNumJoints> torque{};   ///< estimated torque M = k_C i (sec 3.1) [N m]
  /// Overload error bit of each servo's status (torque off until re-enabled); maps to
  /// stack::ServoFlag::kServoOverload.
  std::array<bool, kNumJoints> overload{};
  std::array<double, 2> stamp = {kNeverUpdated, kNeverUpdated};  ///< per bus (BusOf) [s]
  std::array<std::int64_t, 2> count{};                           ///< updates per bus
};

/// Supply voltage and current at the battery (Table 1: 20 Hz); each reading is the mean
/// over the sensor period.
struct PowerReading {
  double voltage = 0.0;          ///< U [V]
  double current = 0.0;          ///< I [A]
  double stamp = kNeverUpdated;  ///< [s]
  std::int64_t count = 0;
};

/// Ground-truth body pose and twist (total station, sec 5.1), noise-free.
struct GroundTruthReading {
  Vec3 p_WB = Vec3::Zero();  ///< [m]
  Mat3 R_WB = Mat3::Identity();
  Vec3 v_WB = Vec3::Zero();        ///< body origin velocity in W [m/s]
  Vec3 omega_WB_B = Vec3::Zero();  ///< body angular velocity in B [rad/s]
  double stamp = kNeverUpdated;    ///< [s]
  std::int64_t count = 0;
};

/// Everything the controller may read.
struct SensorReadings {
  ImuReading imu;
  JointReading joints;
  PowerReading power;
  GroundTruthReading truth;
};

/// The true physical state the sensors measure, filled by World after every physics step.
struct SensorTruth {
  double time = 0.0;  ///< [s]
  Eigen::Quaterniond q_WI = Eigen::Quaterniond::Identity();
  Vec3 omega_WI_I = Vec3::Zero();            ///< [rad/s]
  Vec3 f_I = Vec3::Zero();                   ///< specific force [m/s^2]
  std::array<double, kNumJoints> q{};        ///< [rad]
  std::array<double, kNumJoints> current{};  ///< [A]
  std::array<bool, kNumJoints> overload{};   ///< Overload error raised
  double battery_voltage = 0.0;              ///< [V]
  double battery_current = 0.0;              ///< [A]
  Vec3 p_WB = Vec3::Zero();
  Mat3 R_WB = Mat3::Identity();
  Vec3 v_WB = Vec3::Zero();
  Vec3 omega_WB_B = Vec3::Zero();
};

/// Samples SensorTruth into SensorReadings at each sensor's rate. Sensor k with period T and
/// phase offset o updates at the first Sample call with time >= o + n T, n = 0, 1, ...
/// (bus 2 has o = T/2, all others o = 0). Allocation-free after construction.
///
/// IMU (ImuConfig, 3DM-GX3-25 figures). Each output sample, per axis:
///   y_k = clip(mean of the true signal over the output period + b_k + n_k, +/- range),
/// rounded to float32 (the device sends IEEE-754 floats). The mean over the period stands for
/// the device's internal oversampling and averaging filter. n_k is white with std
/// N sqrt(rate) (noise density N: a white process of PSD N^2 averaged over 1/rate).
/// Bias b_k = b_0 + m_k: b_0 is drawn once per run with std gyro/accel_bias_initial; m_k is
/// a first-order Gauss-Markov process started at 0 with correlation time tau_b =
/// bias_correlation_time and steady-state std sigma_m = B / 0.618, B the data sheet's in-run
/// bias stability: m_{k+1} = phi m_k + sigma_m sqrt(1 - phi^2) w_k, phi = exp(-h / tau_b).
/// Why: a data sheet's bias stability is the floor of the Allan deviation; the Allan
/// deviation of a Gauss-Markov process peaks at 0.618 sigma_m at averaging time 1.89 tau_b,
/// so the bias part of the model's Allan curve reaches B there and nowhere exceeds it, and
/// the bias stays bounded in long runs (a pure random walk would not). The attitude
/// (UpdateAttitude) starts once from the true attitude, as the device initialises at rest, and from
/// then on sees only y_k.
class SensorModel {
 public:
  /// Noise is drawn from std::mt19937 seeded with `seed`; the turn-on biases are drawn here.
  SensorModel(const model::RobotModel& robot, const SensorsConfig& config, std::uint64_t seed);

  /// Updates every sensor that is due at truth.time (call after every physics step).
  void Sample(const SensorTruth& truth);

  const SensorReadings& readings() const { return readings_; }
  /// The gyro bias b_k of the latest IMU sample (turn-on bias plus in-run wander) [rad/s].
  const Vec3& gyro_bias() const { return gyro_bias_.value; }
  /// The accelerometer bias of the latest IMU sample [m/s^2].
  const Vec3& accel_bias() const { return accel_bias_.value; }

 private:
  /// Bias of one IMU channel triad: b = b_0 + m, m first-order Gauss-Markov.
  struct Bias {
    Vec3 initial = Vec3::Zero();  ///< b_0
    Vec3 wander = Vec3::Zero();   ///< m
    Vec3 value = Vec3::Zero();    ///< b_0 + m
    double phi = 1.0;             ///< exp(-h / tau_b) per output period
    double step_sigma = 0.0;      ///< sigma_m sqrt(1 - phi^2)
  };
  /// Whether the sensor with this period/offset is due at time t; advances its counter.
  static bool Due(double t, double period, double offset, std::int64_t& next_index);
  double Gauss(double sigma);
  Vec3 Gauss3(double sigma);
  Bias MakeBias(double initial_sigma, double stability);
  void AdvanceBias(Bias& bias);
  /// One raw output triad: bias, white noise with std sigma, saturation, float32.
  Vec3 RawSample(const Vec3& mean, const Bias& bias, double sigma, double range);
  void SampleImu(const SensorTruth& truth);
  void SampleBus(int bus, const SensorTruth& truth);

  SensorsConfig config_;
  std::array<double, kNumJoints> k_C_{};  ///< torque constant per joint [N m/A]
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Bias gyro_bias_;
  Bias accel_bias_;
  Vec3 omega_sum_ = Vec3::Zero();  ///< true rate summed over the IMU period [rad/s]
  Vec3 f_sum_ = Vec3::Zero();      ///< true specific force summed over the period [m/s^2]
  int imu_samples_ = 0;            ///< physics steps summed
  AttitudeFilter attitude_;        ///< the on-board filter
  SensorReadings readings_;
  std::int64_t next_imu_ = 0;
  std::array<std::int64_t, 2> next_bus_{};
  std::int64_t next_power_ = 0;
  std::int64_t next_truth_ = 0;
  double voltage_sum_ = 0.0;
  double current_sum_ = 0.0;
  int power_samples_ = 0;
};

}  // namespace weaver::sim
