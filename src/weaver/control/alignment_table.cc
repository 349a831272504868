#include "weaver/control/alignment_table.h"

#include <algorithm>
#include <cmath>

#include "weaver/common/angles.h"

namespace weaver::control {
namespace {

// Nodes along one angle spanning [-max, max] no further apart than `step`.
int NodeCount(double max, double step) {
  if (!(max > 0.0)) return 1;
  if (!(step > 0.0)) return 2;  // not a spacing (the config bounds it): the range's ends
  return static_cast<int>(std::ceil(2.0 * max / step - 1e-9)) + 1;
}

// Position of `angle` on a node axis starting at -max with spacing `spacing` and `n` nodes:
// the cell's first node index and the fraction into the cell, both clamped to the axis.
struct AxisCoordinate {
  int cell = 0;
  double fraction = 0.0;
};
AxisCoordinate Locate(double angle, double max, double spacing, int n) {
  if (n < 2) return {};
  const double a = std::isfinite(angle) ? std::clamp(angle, -max, max) : 0.0;
  // Rounding in (a + max) / spacing must not move a node's own angle off the node.
  const double u = std::round((a + max) / spacing * 1e9) * 1e-9;
  const int cell = std::clamp(static_cast<int>(std::floor(u)), 0, n - 2);
  return {cell, std::clamp(u - cell, 0.0, 1.0)};
}

}  // namespace

Vec3 GravityInBody(double roll, double pitch) {
  const Mat3 R_GB =
      FromRollPitchYaw({std::isfinite(roll) ? roll : 0.0, std::isfinite(pitch) ? pitch : 0.0, 0.0});
  return R_GB.transpose() * Vec3(0.0, 0.0, -1.0);
}

AlignmentTable::AlignmentTable(kinematics::ForceEllipsoidAligner aligner, const Mat3& R_BL,
                               const AlignmentTableRange& range)
    : roll_max_(std::max(range.roll_max, 0.0)), pitch_max_(std::max(range.pitch_max, 0.0)) {
  n_roll_ = NodeCount(roll_max_, range.step);
  n_pitch_ = NodeCount(pitch_max_, range.step);
  step_roll_ = n_roll_ > 1 ? 2.0 * roll_max_ / (n_roll_ - 1) : 0.0;
  step_pitch_ = n_pitch_ > 1 ? 2.0 * pitch_max_ / (n_pitch_ - 1) : 0.0;
  nodes_.resize(static_cast<std::size_t>(n_roll_ * n_pitch_));
  for (int i = 0; i < n_roll_; ++i) {
    for (int j = 0; j < n_pitch_; ++j) {
      const Vec3 gravity_L = R_BL.transpose() * GravityInBody(roll_at(i), pitch_at(j));
      nodes_[static_cast<std::size_t>(i * n_pitch_ + j)] = aligner.Solve(gravity_L);
    }
  }
}

kinematics::FootOrientation AlignmentTable::Lookup(double roll, double pitch) const {
  if (nodes_.empty()) return {};
  const AxisCoordinate r = Locate(roll, roll_max_, step_roll_, n_roll_);
  const AxisCoordinate p = Locate(pitch, pitch_max_, step_pitch_, n_pitch_);
  const int i1 = std::min(r.cell + 1, n_roll_ - 1);
  const int j1 = std::min(p.cell + 1, n_pitch_ - 1);
  const kinematics::FootOrientation* corner[4] = {&node(r.cell, p.cell), &node(r.cell, j1),
                                                  &node(i1, p.cell), &node(i1, j1)};
  double w[4] = {(1.0 - r.fraction) * (1.0 - p.fraction), (1.0 - r.fraction) * p.fraction,
                 r.fraction * (1.0 - p.fraction), r.fraction * p.fraction};
  // Where two basins meet in the cell, blend only the corners in the nearest corner's basin
  // (their weights renormalised): a blend of two unrelated optima would be neither.
  const int nearest = static_cast<int>(std::max_element(w, w + 4) - w);
  double total = 0.0;
  for (int k = 0; k < 4; ++k) {
    const bool same_basin = std::abs(corner[k]->delta - corner[nearest]->delta) <= kBasinSpread &&
                            std::abs(corner[k]->beta - corner[nearest]->beta) <= kBasinSpread;
    if (!same_basin) w[k] = 0.0;
    total += w[k];
  }
  kinematics::FootOrientation o{0.0, 0.0};
  for (int k = 0; k < 4; ++k) {
    o.delta += w[k] / total * corner[k]->delta;
    o.beta += w[k] / total * corner[k]->beta;
  }
  return o;
}

}  // namespace weaver::control
