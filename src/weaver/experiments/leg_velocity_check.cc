#include "weaver/experiments/leg_velocity_check.h"

#include <cmath>

namespace weaver::experiments {

namespace {
/// History kept: longer than the longest vio.leg_velocity_period (1 s).
constexpr double kHistory_s = 2.0;
/// A leg velocity's interval ends on ticks; a truth sample this close is the same tick.
constexpr double kSameTick_s = 5e-4;
}  // namespace

const LegVelocityCheck::Truth* LegVelocityCheck::TruthAt(double t) const {
  for (auto it = truth_.rbegin(); it != truth_.rend(); ++it) {
    if (std::abs(it->t - t) <= kSameTick_s) return &*it;
    if (it->t < t - kSameTick_s) break;
  }
  return nullptr;
}

void LegVelocityCheck::Tick(double t, const Pose3& X_WB_true, const vio::LegVelocity& last,
                            std::uint64_t queued) {
  truth_.push_back({t, X_WB_true});
  while (!truth_.empty() && truth_.front().t < t - kHistory_s) truth_.pop_front();
  if (queued == seen_) return;
  seen_ = queued;
  const Truth* start = TruthAt(last.stamp - 0.5 * last.span);
  const Truth* end = TruthAt(last.stamp + 0.5 * last.span);
  if (start == nullptr || end == nullptr || !(last.span > 0.0)) return;
  // The true mean velocity over the interval, in the true B at its end (as the feed expresses
  // the legs' in its B at the end).
  const Vec3 v_true = end->X_WB.linear().transpose() *
                      (end->X_WB.translation() - start->X_WB.translation()) / (end->t - start->t);
  const Vec3 e = last.v_WB_B - v_true;
  ++checked_;
  sum_ += e;
  sum_sq_ += e.cwiseProduct(e);
  sum_truth_x_ += v_true.x();
  sum_legs_x_ += last.v_WB_B.x();
}

LegVelocityFigures LegVelocityCheck::figures() const {
  LegVelocityFigures f;
  f.checked = checked_;
  if (checked_ == 0) return f;
  const double n = static_cast<double>(checked_);
  f.bias = sum_ / n;
  f.rms = (sum_sq_ / n).cwiseSqrt();
  f.truth_forward = sum_truth_x_ / n;
  f.legs_forward = sum_legs_x_ / n;
  return f;
}

}  // namespace weaver::experiments
