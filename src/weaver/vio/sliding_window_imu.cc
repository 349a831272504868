#include <algorithm>
#include <cmath>
#include <limits>

#include "weaver/vio/sliding_window_estimator.h"  // IWYU pragma: associated

// The window's IMU buffer: integrated between two instants (zero-order hold), its saturated
// samples, the gyro at an instant, and the state propagated past the newest keyframe.

namespace weaver::vio {
namespace {

// A sample component at the device's full scale `range` (it rounds to float32 there).
bool AtFullScale(double value, double range) {
  constexpr double kFullScale = 0.999;
  return std::abs(value) >= kFullScale * range;
}

}  // namespace

void SlidingWindowEstimator::IntegrateImu(double t0, double t1, ImuPreintegration* pre) const {
  // Sample k holds on [t_k, t_k+1); the first one also before it, the last one after it.
  const double inf = std::numeric_limits<double>::infinity();
  const std::size_t n = imu_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double lo = k == 0 ? -inf : imu_[k].stamp;
    const double hi = k + 1 == n ? inf : imu_[k + 1].stamp;
    if (lo >= t1) break;
    const double a = std::max(lo, t0);
    const double b = std::min(hi, t1);
    if (b > a) {
      const ImuMeasurement& m = imu_[k];
      pre->Integrate(m.omega_I, m.f_I, b - a, ClipSigma(m.f_I, config_.accel_range),
                     ClipSigma(m.omega_I, config_.gyro_range));
    }
  }
}

// Per axis: 0 within the full scale, clip_sigma full scales at it (the true value lay beyond).
Vec3 SlidingWindowEstimator::ClipSigma(const Vec3& sample, double range) const {
  Vec3 sigma = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    if (AtFullScale(sample[i], range)) sigma[i] = config_.clip_sigma * range;
  }
  return sigma;
}

// Whether a sample that holds somewhere in [t0, t1] (IntegrateImu's rule) is at full scale.
bool SlidingWindowEstimator::SaturatedBetween(double t0, double t1) const {
  const std::size_t n = imu_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const bool before = k + 1 < n && imu_[k + 1].stamp <= t0;
    if (before) continue;
    if (k > 0 && imu_[k].stamp >= t1) break;
    if (AtFullScale(imu_[k].f_I.cwiseAbs().maxCoeff(), config_.accel_range) ||
        AtFullScale(imu_[k].omega_I.cwiseAbs().maxCoeff(), config_.gyro_range)) {
      return true;
    }
  }
  return false;
}

Vec3 SlidingWindowEstimator::GyroAt(double t) const {
  if (imu_.empty()) return Vec3::Zero();
  const ImuMeasurement* m = &imu_.front();
  for (const ImuMeasurement& s : imu_) {
    if (s.stamp > t) break;
    m = &s;
  }
  return m->omega_I;
}

NavState SlidingWindowEstimator::Propagate(double t) const {
  if (keyframes_.empty()) return latest_;
  const Keyframe& kf = keyframes_.back();
  const ImuState s = StateOf(kf);
  ImuPreintegration pre(config_.imu, s.gyro_bias, s.accel_bias);
  IntegrateImu(kf.stamp, t, &pre);
  return ToNavState(pre.Predict(s), GyroAt(t) - s.gyro_bias, std::max(t, kf.stamp));
}

}  // namespace weaver::vio
