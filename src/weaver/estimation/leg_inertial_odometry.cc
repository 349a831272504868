#include "weaver/estimation/leg_inertial_odometry.h"

#include <cmath>
#include <cstddef>
#include <utility>

namespace weaver::estimation {
namespace {

bool IsFinite(const LegInertialMeasurement& m) {
  if (!std::isfinite(m.stamp) || !std::isfinite(m.rpy_WB.roll) || !std::isfinite(m.rpy_WB.pitch) ||
      !std::isfinite(m.rpy_WB.yaw)) {
    return false;
  }
  for (const Vec3& p : m.p_BF) {
    if (!p.allFinite()) return false;
  }
  return true;
}

// Median of the first n values (n >= 1; the mean of the middle two for even n), sorted in place
// by insertion (n <= 6).
double Median(std::array<double, kOdometryFeet>& v, int n) {
  for (int i = 1; i < n; ++i) {
    for (int j = i; j > 0 && v[static_cast<std::size_t>(j)] < v[static_cast<std::size_t>(j - 1)];
         --j) {
      std::swap(v[static_cast<std::size_t>(j)], v[static_cast<std::size_t>(j - 1)]);
    }
  }
  const auto at = [&v](int k) { return v[static_cast<std::size_t>(k)]; };
  return n % 2 == 1 ? at(n / 2) : 0.5 * (at(n / 2 - 1) + at(n / 2));
}

}  // namespace

void LegInertialOdometry::Reset(const PoseEstimate& initial) {
  estimate_ = initial;
  estimate_.valid = true;
  started_ = true;
  have_previous_ = false;
  no_support_count_ = 0;
  rejected_count_ = 0;
}

LegOdometryStatus LegInertialOdometry::Update(const LegInertialMeasurement& m) {
  if (!started_) return LegOdometryStatus::kNotStarted;
  if (!IsFinite(m) || (have_previous_ && m.stamp <= previous_.stamp)) {
    ++rejected_count_;
    return LegOdometryStatus::kRejected;
  }
  estimate_.roll = m.rpy_WB.roll;
  estimate_.pitch = m.rpy_WB.pitch;
  estimate_.yaw = m.rpy_WB.yaw;
  estimate_.stamp = m.stamp;
  if (!have_previous_) {
    previous_ = m;
    have_previous_ = true;
    return LegOdometryStatus::kFirst;
  }

  // The displacement implied by each foot that stayed on the ground, per axis of W.
  const Mat3 R_WB_prev = FromRollPitchYaw(previous_.rpy_WB);
  const Mat3 R_WB = FromRollPitchYaw(m.rpy_WB);
  std::array<std::array<double, kOdometryFeet>, 3> d{};
  int count = 0;
  for (std::size_t i = 0; i < m.p_BF.size(); ++i) {
    if (!m.stance[i] || !previous_.stance[i]) continue;
    const Vec3 d_i = R_WB_prev * previous_.p_BF[i] - R_WB * m.p_BF[i];
    for (int a = 0; a < 3; ++a)
      d[static_cast<std::size_t>(a)][static_cast<std::size_t>(count)] = d_i[a];
    ++count;
  }
  previous_ = m;
  if (count == 0) {
    ++no_support_count_;
    return LegOdometryStatus::kNoSupport;
  }
  for (int a = 0; a < 3; ++a) estimate_.p_WB[a] += Median(d[static_cast<std::size_t>(a)], count);
  return LegOdometryStatus::kUpdated;
}

}  // namespace weaver::estimation
