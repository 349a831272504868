#include "weaver/sim/sensors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "weaver/common/angles.h"
#include "weaver/common/types.h"

namespace weaver::sim {
namespace {

constexpr double kDt = 0.002;  // physics step the World samples at [s]

SensorsConfig NoiseFree() {
  SensorsConfig c;
  c.imu.gyro_noise_density = 0.0;
  c.imu.gyro_bias_initial = 0.0;
  c.imu.gyro_bias_stability = 0.0;
  c.imu.accel_noise_density = 0.0;
  c.imu.accel_bias_initial = 0.0;
  c.imu.accel_bias_stability = 0.0;
  c.joints.current_noise = 0.0;
  c.power.voltage_noise = 0.0;
  c.power.current_noise = 0.0;
  return c;
}

SensorTruth TruthAt(int step) {
  SensorTruth t;
  t.time = step * kDt;
  t.battery_voltage = 25.9;
  t.battery_current = 4.0 + 0.001 * step;
  for (int i = 0; i < kNumJoints; ++i) {
    t.q[static_cast<std::size_t>(i)] = 0.1 * i - 1.0 + 1e-4 * step;
    t.current[static_cast<std::size_t>(i)] = 0.05 * i;
  }
  t.omega_WI_I = Vec3(0.1, -0.2, 0.3);
  t.f_I = Vec3(0.0, 0.0, kGravity);
  return t;
}

TEST(SensorsTest, EachSensorUpdatesAtItsRate) {
  const model::RobotModel robot{model::RobotConfig{}};
  SensorModel sensors(robot, SensorsConfig{}, 1);
  sensors.Sample(TruthAt(0));
  const SensorReadings start = sensors.readings();
  for (int k = 1; k <= 500; ++k) sensors.Sample(TruthAt(k));  // one second
  const SensorReadings& r = sensors.readings();
  EXPECT_EQ(r.imu.count - start.imu.count, 100);
  EXPECT_EQ(r.joints.count[0] - start.joints.count[0], 50);
  EXPECT_EQ(r.joints.count[1] - start.joints.count[1], 50);
  EXPECT_EQ(r.power.count - start.power.count, 20);
  EXPECT_EQ(r.truth.count - start.truth.count, 4);
  // Bus 2 is staggered by half its period; stamps tell the age of each reading.
  EXPECT_NEAR(r.joints.stamp[0], 1.0, 1e-9);
  EXPECT_NEAR(r.joints.stamp[1], 0.99, 1e-9);
  EXPECT_NEAR(r.truth.stamp, 1.0, 1e-9);
}

TEST(SensorsTest, NothingIsReadBeforeTheFirstSample) {
  const model::RobotModel robot{model::RobotConfig{}};
  SensorModel sensors(robot, SensorsConfig{}, 1);
  EXPECT_TRUE(std::isinf(sensors.readings().imu.stamp));
  sensors.Sample(TruthAt(0));
  EXPECT_EQ(sensors.readings().imu.stamp, 0.0);
  EXPECT_EQ(sensors.readings().joints.count[1], 0);  // bus 2 first reads at 10 ms
}

TEST(SensorsTest, EncodersAreQuantisedToCounts) {
  const model::RobotModel robot{model::RobotConfig{}};
  SensorModel sensors(robot, NoiseFree(), 1);
  sensors.Sample(TruthAt(0));
  sensors.Sample(TruthAt(5));  // bus 2 at 10 ms
  const double step = 2.0 * kPi / 4096.0;
  const SensorTruth truth0 = TruthAt(0);
  const SensorTruth truth5 = TruthAt(5);
  for (LegId leg : kAllLegs) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const auto i = static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)));
      const double q = sensors.readings().joints.q[i];
      const double counts = q / step;
      EXPECT_NEAR(counts, std::round(counts), 1e-9);
      const double truth = BusOf(leg) == 0 ? truth0.q[i] : truth5.q[i];
      EXPECT_LE(std::abs(q - truth), 0.5 * step + 1e-12);
    }
  }
}

TEST(SensorsTest, TorqueEstimateIsKcTimesCurrent) {
  const model::RobotModel robot{model::RobotConfig{}};
  SensorModel sensors(robot, NoiseFree(), 1);
  sensors.Sample(TruthAt(0));
  sensors.Sample(TruthAt(5));
  const JointReading& j = sensors.readings().joints;
  const auto femur = static_cast<std::size_t>(JointIndex(LegId::kLeftMiddle, JointId::kFemur));
  const auto tibia = static_cast<std::size_t>(JointIndex(LegId::kRightFront, JointId::kTibia));
  EXPECT_NEAR(j.current[femur], 0.05 * static_cast<double>(femur), 1e-12);
  // k_C = stall torque / stall current (e-manual, 12 V).
  EXPECT_NEAR(j.torque[femur], 8.4 / 5.2 * j.current[femur], 1e-12);  // MX-106
  EXPECT_NEAR(j.torque[tibia], 6.0 / 4.1 * j.current[tibia], 1e-12);  // MX-64
}

TEST(SensorsTest, PowerReadingIsTheMeanOverItsPeriod) {
  const model::RobotModel robot{model::RobotConfig{}};
  SensorModel sensors(robot, NoiseFree(), 1);
  for (int k = 0; k <= 25; ++k) sensors.Sample(TruthAt(k));  // second reading at 50 ms
  // Steps 1..25 average to step 13: 4.0 + 0.013 A.
  EXPECT_NEAR(sensors.readings().power.current, 4.013, 1e-12);
  EXPECT_NEAR(sensors.readings().power.voltage, 25.9, 1e-12);
}

// A static or moving IMU: the truth at time t of an attitude R_WI(t) = Rz(w t) Ry(pitch)
// Rx(roll + roll_rate t), the IMU at the centre of rotation (no linear acceleration).
struct ImuMotion {
  double roll = 0.0;       ///< [rad]
  double pitch = 0.0;      ///< [rad]
  double roll_rate = 0.0;  ///< [rad/s]
  double yaw_rate = 0.0;   ///< w, about the vertical of W [rad/s]

  Mat3 R_WI(double t) const {
    return FromRollPitchYaw({roll + roll_rate * t, pitch, yaw_rate * t});
  }
  SensorTruth At(double t) const {
    SensorTruth truth;
    truth.time = t;
    const Mat3 R = R_WI(t);
    truth.q_WI = Eigen::Quaterniond(R);
    // omega_I = Rx^T Ry^T (0, 0, w) + (roll rate, 0, 0).
    const Mat3 R_tilt = FromRollPitchYaw({roll + roll_rate * t, pitch, 0.0});
    truth.omega_WI_I = R_tilt.transpose() * Vec3(0.0, 0.0, yaw_rate) + Vec3(roll_rate, 0, 0);
    truth.f_I = R.transpose() * Vec3(0.0, 0.0, kGravity);
    return truth;
  }
};

// Angle between the estimated and the true "up" axis of I [rad].
double TiltError(const Eigen::Quaterniond& q_WI, const Mat3& R_WI) {
  const Vec3 z_est = q_WI.conjugate() * Vec3::UnitZ();
  const Vec3 z_true = R_WI.transpose() * Vec3::UnitZ();
  return std::atan2(z_est.cross(z_true).norm(), z_est.dot(z_true));
}

constexpr double kImuPeriod = 0.01;  // 100 Hz [s]
// The data sheet's attitude accuracy (3DM-GX3-25: +/-0.5 deg static, +/-2 deg dynamic).
constexpr double kStaticAccuracy = DegToRad(0.5);
constexpr double kDynamicAccuracy = DegToRad(2.0);

SensorsConfig BiasFree() {
  SensorsConfig c;
  c.imu.gyro_bias_initial = 0.0;
  c.imu.gyro_bias_stability = 0.0;
  c.imu.accel_bias_initial = 0.0;
  c.imu.accel_bias_stability = 0.0;
  return c;
}

TEST(SensorsTest, ImuWhiteNoiseStdIsDensityTimesRootRate) {
  const model::RobotModel robot{model::RobotConfig{}};
  const SensorsConfig c = BiasFree();
  SensorModel sensors(robot, c, 5);
  const ImuMotion still{.roll = 0.1, .pitch = -0.05};
  // 20000 samples x 3 axes: the relative std error of a sample std is 1/sqrt(2 n) = 0.3 %;
  // 2 % is about seven of those.
  constexpr int kSamples = 20000;
  constexpr double kRelTol = 0.02;
  Vec3 sum_sq_gyro = Vec3::Zero();
  Vec3 sum_sq_accel = Vec3::Zero();
  for (int k = 0; k < kSamples; ++k) {
    const SensorTruth truth = still.At(k * kImuPeriod);
    sensors.Sample(truth);
    const ImuReading& imu = sensors.readings().imu;
    sum_sq_gyro += (imu.omega_WI_I - truth.omega_WI_I).cwiseAbs2();
    sum_sq_accel += (imu.f_I - truth.f_I).cwiseAbs2();
  }
  const double gyro_sigma = c.imu.gyro_noise_density * std::sqrt(c.imu.rate);
  const double accel_sigma = c.imu.accel_noise_density * std::sqrt(c.imu.rate);
  EXPECT_NEAR(gyro_sigma, DegToRad(0.3), 1e-12);  // 0.03 deg/s/rtHz at 100 Hz
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(std::sqrt(sum_sq_gyro[i] / kSamples), gyro_sigma, kRelTol * gyro_sigma);
    EXPECT_NEAR(std::sqrt(sum_sq_accel[i] / kSamples), accel_sigma, kRelTol * accel_sigma);
  }
}

TEST(SensorsTest, GyroBiasWanderHasTheDataSheetAllanFloor) {
  const model::RobotModel robot{model::RobotConfig{}};
  SensorsConfig c = NoiseFree();
  c.imu.gyro_bias_stability = SensorsConfig{}.imu.gyro_bias_stability;
  c.imu.bias_correlation_time = 2.0;  // short, so that a fast run spans 2000 correlation times
  SensorModel sensors(robot, c, 11);
  const ImuMotion still;
  constexpr int kSamples = 400000;  // 4000 s at 100 Hz
  std::vector<double> b(kSamples);
  double sum_sq = 0.0;
  int n_sq = 0;
  for (int k = 0; k < kSamples; ++k) {
    sensors.Sample(still.At(k * kImuPeriod));
    b[static_cast<std::size_t>(k)] = sensors.readings().imu.omega_WI_I.x();
    // Steady state after ten correlation times.
    if (k * kImuPeriod > 10.0 * c.imu.bias_correlation_time) {
      sum_sq += b[static_cast<std::size_t>(k)] * b[static_cast<std::size_t>(k)];
      ++n_sq;
    }
  }
  // Steady-state std B / 0.618 (sensors.h). About 1000 independent stretches of 2 tau: the
  // std estimate is good to ~2 %; 10 % allows for the correlation within a stretch.
  const double B = c.imu.gyro_bias_stability;
  EXPECT_NEAR(std::sqrt(sum_sq / n_sq), B / 0.618, 0.1 * B / 0.618);
  // Allan deviation at averaging time 1.89 tau, its peak: the data sheet's stability.
  const auto m =
      static_cast<std::size_t>(std::lround(1.89 * c.imu.bias_correlation_time / kImuPeriod));
  std::vector<double> means;
  for (std::size_t j = 0; j + m <= b.size(); j += m) {
    double s = 0.0;
    for (std::size_t i = j; i < j + m; ++i) s += b[i];
    means.push_back(s / static_cast<double>(m));
  }
  double avar = 0.0;
  for (std::size_t j = 1; j < means.size(); ++j) avar += std::pow(means[j] - means[j - 1], 2);
  avar /= 2.0 * static_cast<double>(means.size() - 1);
  // ~1000 clusters: ADEV relative std error ~ 1/sqrt(2 * 1000) ~ 2 %; 10 % tolerance.
  EXPECT_NEAR(std::sqrt(avar), B, 0.1 * B);
}

TEST(SensorsTest, BiasWanderGrowsFromTheTurnOnBiasAtTheDefaultCorrelationTime) {
  const model::RobotModel robot{model::RobotConfig{}};
  const SensorsConfig c;  // data-sheet figures, 100 s correlation time
  const ImuMotion still;
  constexpr double kDuration = 50.0;  // [s]
  // Spread of b(t) - b(0) over 40 runs x 3 axes: sigma_m sqrt(1 - exp(-2 t / tau)).
  double sum_sq = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SensorModel sensors(robot, c, seed);
    sensors.Sample(still.At(0.0));
    const Vec3 b0 = sensors.gyro_bias();
    for (int k = 1; k <= static_cast<int>(kDuration / kImuPeriod); ++k) {
      sensors.Sample(still.At(k * kImuPeriod));
    }
    sum_sq += (sensors.gyro_bias() - b0).squaredNorm();
    n += 3;
  }
  const double expected = c.imu.gyro_bias_stability / 0.618 *
                          std::sqrt(1.0 - std::exp(-2.0 * kDuration / c.imu.bias_correlation_time));
  // 120 values: relative std error of their std ~ 6.5 %; 25 % is about four of those.
  EXPECT_NEAR(std::sqrt(sum_sq / n), expected, 0.25 * expected);
}

TEST(SensorsTest, AttitudeAtRestHoldsRollPitchAndYawDriftsWithTheGyroBias) {
  const model::RobotModel robot{model::RobotConfig{}};
  const SensorsConfig c;  // full data-sheet noise and biases
  SensorModel sensors(robot, c, 3);
  const ImuMotion still{.roll = DegToRad(3.0), .pitch = DegToRad(-2.0)};
  const Mat3 R = still.R_WI(0.0);
  const Vec3 z_I = R.transpose() * Vec3::UnitZ();
  constexpr double kDuration = 60.0;  // [s]
  double yaw_drift = 0.0;             // integral of the bias about the vertical [rad]
  int k = 0;
  for (; k * kDt <= kDuration; ++k) {
    const std::int64_t count = sensors.readings().imu.count;
    sensors.Sample(still.At(k * kDt));
    if (sensors.readings().imu.count > 1 && sensors.readings().imu.count != count) {
      yaw_drift += kImuPeriod * sensors.gyro_bias().dot(z_I);
    }
  }
  const ImuReading& imu = sensors.readings().imu;
  // Steady state of the tilt loop: tau times the horizontal gyro bias, plus the tilt the
  // accelerometer bias gives (|b_a| / g), within the data sheet's static figure.
  const Vec3 b = sensors.gyro_bias();
  const double b_h = (b - b.dot(z_I) * z_I).norm();
  const double tilt = TiltError(imu.q_WI, R);
  EXPECT_LT(tilt, kStaticAccuracy);
  EXPECT_NEAR(tilt, c.imu.tilt_time_constant * b_h, sensors.accel_bias().norm() / kGravity + 1e-3);
  // Yaw: the integrated vertical bias; the white noise adds N sqrt(t) = 0.004 rad (1 sigma).
  const double yaw_error = WrapToPi(imu.rpy.yaw - 0.0);
  EXPECT_GT(std::abs(yaw_drift), 0.05);  // this seed's bias drifts visibly: the test has teeth
  EXPECT_NEAR(yaw_error, yaw_drift, 0.015);
}

TEST(SensorsTest, AttitudeTracksRollPitchUnderATiltedConstantRateRotation) {
  const model::RobotModel robot{model::RobotConfig{}};
  const SensorsConfig c;
  SensorModel sensors(robot, c, 7);
  // Turning at 0.5 rad/s about the vertical, pitched 10 deg, rolling over at 2.3 deg/s.
  const ImuMotion turn{
      .roll = DegToRad(5.0), .pitch = DegToRad(10.0), .roll_rate = 0.04, .yaw_rate = 0.5};
  double worst = 0.0;
  for (int k = 0; k * kDt <= 10.0; ++k) {
    const double t = k * kDt;
    sensors.Sample(turn.At(t));
    const ImuReading& imu = sensors.readings().imu;
    if (imu.stamp == t) worst = std::max(worst, TiltError(imu.q_WI, turn.R_WI(t)));
  }
  EXPECT_LT(worst, kDynamicAccuracy);
  const RollPitchYaw rpy = sensors.readings().imu.rpy;
  EXPECT_NEAR(rpy.roll, DegToRad(5.0) + 0.4, kDynamicAccuracy);
  EXPECT_NEAR(rpy.pitch, DegToRad(10.0), kDynamicAccuracy);
}

TEST(SensorsTest, ImuReadingsAreSeeded) {
  const model::RobotModel robot{model::RobotConfig{}};
  SensorModel a(robot, SensorsConfig{}, 42);
  SensorModel b(robot, SensorsConfig{}, 42);
  SensorModel other(robot, SensorsConfig{}, 43);
  const ImuMotion still{.roll = 0.1};
  for (int k = 0; k <= 500; ++k) {
    a.Sample(still.At(k * kDt));
    b.Sample(still.At(k * kDt));
    other.Sample(still.At(k * kDt));
  }
  EXPECT_EQ(a.readings().imu.omega_WI_I, b.readings().imu.omega_WI_I);
  EXPECT_EQ(a.readings().imu.f_I, b.readings().imu.f_I);
  EXPECT_EQ(a.readings().imu.q_WI.coeffs(), b.readings().imu.q_WI.coeffs());
  EXPECT_EQ(a.gyro_bias(), b.gyro_bias());
  EXPECT_NE(a.gyro_bias(), other.gyro_bias());
  EXPECT_NE(a.readings().imu.omega_WI_I, other.readings().imu.omega_WI_I);
}

TEST(SensorsTest, ImuAveragesOverItsPeriodAndSaturatesAtItsRange) {
  const model::RobotModel robot{model::RobotConfig{}};
  const SensorsConfig c = NoiseFree();
  SensorModel sensors(robot, c, 1);
  SensorTruth truth = TruthAt(0);
  sensors.Sample(truth);
  // Five physics steps per IMU period: the reading is their mean.
  for (int k = 1; k <= 5; ++k) {
    truth = TruthAt(k);
    truth.omega_WI_I = Vec3(0.1 * k, 2.0 * c.imu.gyro_range, 0.0);
    truth.f_I = Vec3(0.0, 0.0, -10.0 * kGravity);
    sensors.Sample(truth);
  }
  const ImuReading& imu = sensors.readings().imu;
  EXPECT_EQ(imu.count, 2);
  EXPECT_NEAR(imu.omega_WI_I.x(), 0.3, 1e-6);  // float32 rounding
  EXPECT_NEAR(imu.omega_WI_I.y(), c.imu.gyro_range, 1e-6);
  EXPECT_NEAR(imu.f_I.z(), -c.imu.accel_range, 1e-5);
}

// The body rocks in pitch (0.3 rad at 1.5 Hz, as in a stall on a step), its pitch integrated
// step by step as the physics does. A sample stands for the output period that ends at its
// stamp: held over (stamp - period, stamp], the samples sum to the pitch (to float32
// rounding); held over the period that starts at the stamp, they run one period late.
TEST(SensorsTest, ImuSampleIsTheAverageOverThePeriodEndingAtItsStamp) {
  const model::RobotModel robot{model::RobotConfig{}};
  const SensorsConfig c = NoiseFree();
  SensorModel sensors(robot, c, 1);
  const double amplitude = 0.3, w = 2.0 * kPi * 1.5;
  double pitch = 0.0;                   // the truth, integrated over the physics steps
  double ending = 0.0, starting = 0.0;  // the samples summed under each reading of the stamp
  double worst_ending = 0.0, worst_starting = 0.0;
  double last_stamp = 0.0, last_rate = 0.0;
  std::int64_t count = 0;
  for (int step = 0; step * kDt <= 2.0; ++step) {
    SensorTruth truth = TruthAt(step);
    truth.omega_WI_I = Vec3(0.0, amplitude * w * std::cos(w * truth.time), 0.0);
    if (step > 0) pitch += truth.omega_WI_I.y() * kDt;
    sensors.Sample(truth);
    const ImuReading& imu = sensors.readings().imu;
    if (imu.count == count) continue;
    count = imu.count;
    ASSERT_NEAR(imu.period, 1.0 / c.imu.rate, 1e-12);
    if (count > 1) {
      ending += imu.omega_WI_I.y() * imu.period;         // (stamp - period, stamp]
      starting += last_rate * (imu.stamp - last_stamp);  // [last stamp, stamp): the last one
      worst_ending = std::max(worst_ending, std::abs(pitch - ending));
      worst_starting = std::max(worst_starting, std::abs(pitch - starting));
    }
    last_stamp = imu.stamp;
    last_rate = imu.omega_WI_I.y();
  }
  std::printf("pitch error: %.6f rad held over the period ending at the stamp, %.6f starting\n",
              worst_ending, worst_starting);
  EXPECT_GT(count, 150);
  EXPECT_LT(worst_ending, 1e-4);
  EXPECT_GT(worst_starting, 0.01);  // about amplitude * w * period = 0.028 rad
}

TEST(SensorsTest, AttitudeFilterPullsTiltTowardsGravityAndLeavesYaw) {
  const ImuConfig c;
  AttitudeFilter filter;
  filter.q_WI = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Vec3::UnitX()));  // 0.1 rad off
  filter.f_bar_I = Vec3(0.0, 0.0, kStandardGravity);                        // truly level
  const Eigen::Quaterniond before = filter.q_WI;
  UpdateAttitude(Vec3::Zero(), filter.f_bar_I, 0.01, c, &filter);
  // The pull is a (f/g0 x z_I), of size a sin(tilt), a = h / tau, about a horizontal axis.
  EXPECT_NEAR(filter.q_WI.angularDistance(before), 0.01 / c.tilt_time_constant * std::sin(0.1),
              1e-12);
  EXPECT_LT(ToRollPitchYaw(filter.q_WI.toRotationMatrix()).roll, 0.1);
  EXPECT_NEAR(ToRollPitchYaw(filter.q_WI.toRotationMatrix()).yaw, 0.0, 1e-12);
}

TEST(SensorsTest, AttitudeFilterAveragesSwayingAccelerationsWithoutBias) {
  const ImuConfig c;
  AttitudeFilter filter;
  filter.f_bar_I = Vec3(0.0, 0.0, kStandardGravity);
  // Level and still, swaying 2 m/s^2 fore and aft at 1 Hz, with a foot-strike jolt of
  // (-1 g, 0, +3 g) once a step and a steady +0.01 g that makes the horizontal mean zero. A
  // pull normalised by |f| (or one that skips the jolt) would tilt by 0.6 deg on average.
  constexpr double kJolt = kStandardGravity;
  double sum = 0.0;
  double worst = 0.0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * kImuPeriod;
    Vec3 f_I(2.0 * std::sin(2.0 * kPi * t) + kJolt / 100.0, 0.0, kStandardGravity);
    if (k % 100 == 25) f_I += Vec3(-kJolt, 0.0, 3.0 * kStandardGravity);
    UpdateAttitude(Vec3::Zero(), f_I, kImuPeriod, c, &filter);
    if (t < 10.0) continue;
    const double pitch = ToRollPitchYaw(filter.q_WI.toRotationMatrix()).pitch;
    sum += pitch;
    worst = std::max(worst, std::abs(pitch));
    ++n;
  }
  // Mean over ten whole periods: zero up to the filters' start-up transient.
  EXPECT_NEAR(sum / n, 0.0, DegToRad(0.05));
  // The sway, 2/g rad through the two lags (0.2 s, 1 s) at 1 Hz: 0.204 x 0.62 x 0.157 =
  // 1.1 deg, plus the jolts' ripple.
  EXPECT_LT(worst, DegToRad(1.5));
}

}  // namespace
}  // namespace weaver::sim
