#include "weaver/estimation/bus_aligned_feet.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace weaver::estimation {
namespace {

/// Two stamps closer than this are the same reading instant [s].
constexpr double kSameInstant = 1e-9;

double Lerp(double a, double b, double s) { return a + s * (b - a); }

}  // namespace

void BusAlignedFeet::Reset() {
  newest_ = {};
  before_ = {};
  tick_newest_ = -1;
  tick_count_ = 0;
  last_tau_ = -std::numeric_limits<double>::infinity();
}

void BusAlignedFeet::TickAt(double tau, RollPitchYaw* rpy,
                            std::array<bool, kOdometryFeet>* stance) const {
  const auto at = [this](int k) -> const Tick& {
    return ticks_[static_cast<std::size_t>((tick_newest_ - k + kTickHistory) % kTickHistory)];
  };
  for (int k = 0; k + 1 < tick_count_; ++k) {
    const Tick& later = at(k);
    const Tick& earlier = at(k + 1);
    if (earlier.t > tau) continue;
    if (later.t <= tau + kSameInstant) {
      *rpy = later.rpy;
      *stance = later.stance;
      return;
    }
    const double s = std::clamp((tau - earlier.t) / (later.t - earlier.t), 0.0, 1.0);
    *rpy = RollPitchYaw{Lerp(earlier.rpy.roll, later.rpy.roll, s),
                        Lerp(earlier.rpy.pitch, later.rpy.pitch, s),
                        WrapToPi(earlier.rpy.yaw + s * WrapToPi(later.rpy.yaw - earlier.rpy.yaw))};
    *stance = earlier.stance;
    return;
  }
  // Older than the history (or a single tick): the oldest tick held.
  const Tick& oldest = at(std::max(tick_count_ - 1, 0));
  *rpy = oldest.rpy;
  *stance = oldest.stance;
}

bool BusAlignedFeet::Update(const FootReadings& r, LegInertialMeasurement* out) {
  tick_newest_ = (tick_newest_ + 1) % kTickHistory;
  ticks_[static_cast<std::size_t>(tick_newest_)] = Tick{r.t, r.rpy_WB, r.stance};
  tick_count_ = std::min(tick_count_ + 1, kTickHistory);

  // A new reading of a foot pushes its newest one back.
  for (std::size_t i = 0; i < newest_.size(); ++i) {
    const double stamp = std::isfinite(r.stamp[i]) ? r.stamp[i] : r.t;
    if (newest_[i].valid && stamp <= newest_[i].stamp + kSameInstant) continue;
    before_[i] = newest_[i];
    newest_[i] = Reading{stamp, r.p_BF[i], r.loaded[i], true};
  }
  // tau: the oldest newest reading among the feet still being read.
  double tau = std::numeric_limits<double>::infinity();
  for (const Reading& n : newest_) {
    if (n.valid && r.t - n.stamp <= max_age_) tau = std::min(tau, n.stamp);
  }
  if (!std::isfinite(tau) || tau <= last_tau_ + kSameInstant) return false;
  last_tau_ = tau;

  out->stamp = tau;
  std::array<bool, kOdometryFeet> stance{};
  TickAt(tau, &out->rpy_WB, &stance);
  for (std::size_t i = 0; i < newest_.size(); ++i) {
    const Reading& n = newest_[i];
    const Reading& b = before_[i];
    out->stance[i] = false;
    if (!stance[i] || !n.valid || r.t - n.stamp > max_age_) continue;
    if (n.stamp <= tau + kSameInstant) {
      out->p_BF[i] = n.p_BF;
      out->stance[i] = n.loaded;
    } else if (b.valid && b.stamp <= tau + kSameInstant) {
      const double s = (tau - b.stamp) / (n.stamp - b.stamp);
      out->p_BF[i] = b.p_BF + s * (n.p_BF - b.p_BF);
      out->stance[i] = b.loaded && n.loaded;
    }
  }
  return true;
}

}  // namespace weaver::estimation
