#include "weaver/sim/sensors.h"

#include <algorithm>
#include <cmath>

#include "weaver/sim/servo.h"

namespace weaver::sim {
namespace {
// Slack for comparing sample times built from whole physics steps [s].
constexpr double kTimeSlack = 1e-9;
// The Allan deviation of a first-order Gauss-Markov process of std sigma peaks at this
// fraction of sigma (at averaging time 1.89 tau); sigma is set so that the peak is the data
// sheet's bias stability (SensorModel doc comment).
constexpr double kGaussMarkovAllanPeak = 0.618;

// The quaternion of the rotation vector v [rad].
Eigen::Quaterniond ExpRotation(const Vec3& v) {
  const double angle = v.norm();
  if (angle <= 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

// Per axis: saturate at +/- range, then round to the float32 the device sends.
Vec3 ClipToFloat(const Vec3& v, double range) {
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    out[i] = static_cast<double>(static_cast<float>(std::clamp(v[i], -range, range)));
  }
  return out;
}
}  // namespace

void UpdateAttitude(const Vec3& omega_WI_I, const Vec3& f_I, double h, const ImuConfig& config,
                    AttitudeFilter* filter) {
  // Propagate with the measured (bias-containing) body rate; carry f_bar into the new I.
  const Eigen::Quaterniond q_step = ExpRotation(h * omega_WI_I);
  const double c = std::min(1.0, h / config.accel_filter_time_constant);
  filter->f_bar_I = (1.0 - c) * (q_step.conjugate() * filter->f_bar_I) + c * f_I;
  const Eigen::Quaterniond q = (filter->q_WI * q_step).normalized();
  // Pull roll and pitch towards the low-passed up direction, linearly in f.
  const Vec3 z_I = q.conjugate() * Vec3::UnitZ();
  const double a = std::min(1.0, h / config.tilt_time_constant);
  filter->q_WI = (q * ExpRotation(a / kStandardGravity * filter->f_bar_I.cross(z_I))).normalized();
}

SensorModel::SensorModel(const model::RobotModel& robot, const SensorsConfig& config,
                         std::uint64_t seed)
    : config_(config), rng_(static_cast<std::mt19937::result_type>(seed)) {
  for (LegId leg : kAllLegs) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const auto joint = static_cast<JointId>(j);
      // k_C of sec 3.1: stall torque over stall current (servo.h), voltage independent.
      k_C_[static_cast<std::size_t>(JointIndex(leg, joint))] =
          robot.servo(joint).stall_torque / robot.servo(joint).stall_current;
    }
  }
  gyro_bias_ = MakeBias(config.imu.gyro_bias_initial, config.imu.gyro_bias_stability);
  accel_bias_ = MakeBias(config.imu.accel_bias_initial, config.imu.accel_bias_stability);
}

double SensorModel::Gauss(double sigma) { return sigma * normal_(rng_); }

Vec3 SensorModel::Gauss3(double sigma) {
  const double x = Gauss(sigma);
  const double y = Gauss(sigma);
  return Vec3(x, y, Gauss(sigma));
}

SensorModel::Bias SensorModel::MakeBias(double initial_sigma, double stability) {
  Bias b;
  b.initial = Gauss3(initial_sigma);
  b.value = b.initial;
  b.phi = std::exp(-1.0 / (config_.imu.rate * config_.imu.bias_correlation_time));
  b.step_sigma = stability / kGaussMarkovAllanPeak * std::sqrt(1.0 - b.phi * b.phi);
  return b;
}

void SensorModel::AdvanceBias(Bias& bias) {
  bias.wander = bias.phi * bias.wander + Gauss3(bias.step_sigma);
  bias.value = bias.initial + bias.wander;
}

Vec3 SensorModel::RawSample(const Vec3& mean, const Bias& bias, double sigma, double range) {
  return ClipToFloat(mean + bias.value + Gauss3(sigma), range);
}

bool SensorModel::Due(double t, double period, double offset, std::int64_t& next_index) {
  const double due_time = offset + static_cast<double>(next_index) * period;
  if (t + kTimeSlack < due_time) return false;
  // Skip sample instants missed by a coarse caller instead of bursting to catch up.
  while (offset + static_cast<double>(next_index) * period <= t + kTimeSlack) ++next_index;
  return true;
}

void SensorModel::Sample(const SensorTruth& truth) {
  const double t = truth.time;
  voltage_sum_ += truth.battery_voltage;
  current_sum_ += truth.battery_current;
  ++power_samples_;
  omega_sum_ += truth.omega_WI_I;
  f_sum_ += truth.f_I;
  ++imu_samples_;

  if (Due(t, 1.0 / config_.imu.rate, 0.0, next_imu_)) SampleImu(truth);

  const double bus_period = 1.0 / config_.joints.rate;
  for (int bus = 0; bus < 2; ++bus) {
    const double offset = 0.5 * bus_period * static_cast<double>(bus);
    if (Due(t, bus_period, offset, next_bus_[static_cast<std::size_t>(bus)])) {
      SampleBus(bus, truth);
    }
  }

  if (Due(t, 1.0 / config_.power.rate, 0.0, next_power_)) {
    PowerReading& p = readings_.power;
    const double n = static_cast<double>(power_samples_);
    p.voltage = voltage_sum_ / n + Gauss(config_.power.voltage_noise);
    p.current = current_sum_ / n + Gauss(config_.power.current_noise);
    p.stamp = t;
    ++p.count;
    voltage_sum_ = 0.0;
    current_sum_ = 0.0;
    power_samples_ = 0;
  }

  if (Due(t, 1.0 / config_.ground_truth_rate, 0.0, next_truth_)) {
    GroundTruthReading& g = readings_.truth;
    g.p_WB = truth.p_WB;
    g.R_WB = truth.R_WB;
    g.v_WB = truth.v_WB;
    g.omega_WB_B = truth.omega_WB_B;
    g.stamp = t;
    ++g.count;
  }
}

void SensorModel::SampleImu(const SensorTruth& truth) {
  const ImuConfig& c = config_.imu;
  ImuReading& imu = readings_.imu;
  // Raw channels: the truth averaged over the output period, biased, noisy, saturated.
  const double n = static_cast<double>(imu_samples_);
  const double root_rate = std::sqrt(c.rate);
  if (imu.count > 0) {
    AdvanceBias(gyro_bias_);
    AdvanceBias(accel_bias_);
  }
  imu.omega_WI_I =
      RawSample(omega_sum_ / n, gyro_bias_, c.gyro_noise_density * root_rate, c.gyro_range);
  imu.f_I = RawSample(f_sum_ / n, accel_bias_, c.accel_noise_density * root_rate, c.accel_range);
  omega_sum_.setZero();
  f_sum_.setZero();
  imu_samples_ = 0;
  // On-board attitude: initialised once from the truth (the device at rest at power-up) and
  // the first raw specific force, then driven by the raw samples alone.
  if (imu.count == 0) {
    attitude_.q_WI = truth.q_WI.normalized();
    attitude_.f_bar_I = imu.f_I;
  } else {
    UpdateAttitude(imu.omega_WI_I, imu.f_I, 1.0 / c.rate, c, &attitude_);
  }
  imu.q_WI = attitude_.q_WI;
  imu.rpy = ToRollPitchYaw(imu.q_WI.toRotationMatrix());
  imu.stamp = truth.time;
  imu.period = 1.0 / c.rate;
  ++imu.count;
}

void SensorModel::SampleBus(int bus, const SensorTruth& truth) {
  JointReading& j = readings_.joints;
  for (LegId leg : kAllLegs) {
    if (BusOf(leg) != bus) continue;
    for (int k = 0; k < kJointsPerLeg; ++k) {
      const auto i = static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(k)));
      j.q[i] = QuantiseAngle(truth.q[i], config_.joints.counts_per_rev);
      j.current[i] = truth.current[i] + Gauss(config_.joints.current_noise);
      j.torque[i] = k_C_[i] * j.current[i];
      j.overload[i] = truth.overload[i];
    }
  }
  const auto b = static_cast<std::size_t>(bus);
  j.stamp[b] = truth.time;
  ++j.count[b];
}

}  // namespace weaver::sim
