#include "weaver/perception/dem.h"

#include <algorithm>
#include <cmath>

namespace weaver::perception {

Pose3 GravityAlignedCameraPose(const Pose3& X_BC, double roll, double pitch) {
  Pose3 X_GB = Pose3::Identity();
  X_GB.linear() = (Eigen::AngleAxisd(pitch, Vec3::UnitY()) * Eigen::AngleAxisd(roll, Vec3::UnitX()))
                      .toRotationMatrix();
  return X_GB * X_BC;
}

Dem::Dem(const DemConfig& config) : config_(config) {
  nx_ = static_cast<int>(std::lround(config.length / config.cell_size));
  ny_ = static_cast<int>(std::lround(config.width / config.cell_size));
  x0_ = config.x_min;
  y0_ = config.y_centre - 0.5 * ny_ * config.cell_size;
  const auto n = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  heights_.assign(n, 0.0);
  sums_.assign(n, 0.0);
  counts_.assign(n, 0);
  state_.assign(n, DemCell::kEmpty);
}

void Dem::Clear() {
  std::fill(heights_.begin(), heights_.end(), 0.0);
  std::fill(state_.begin(), state_.end(), DemCell::kEmpty);
  points_in_patch_ = 0;
  UpdateFractions();
}

void Dem::SetHeight(int ix, int iy, double z) {
  heights_[Index(ix, iy)] = z;
  state_[Index(ix, iy)] = DemCell::kMeasured;
  UpdateFractions();
}

void Dem::Build(const std::vector<Vec3>& points_C, const Pose3& X_GC) {
  std::fill(sums_.begin(), sums_.end(), 0.0);
  std::fill(counts_.begin(), counts_.end(), 0);
  points_in_patch_ = 0;
  const double inv_cell = 1.0 / config_.cell_size;

  // Accumulate the heights of the points that land in the patch.
  for (const Vec3& p_C : points_C) {
    const Vec3 p_G = X_GC * p_C;
    if (!p_G.allFinite()) continue;
    if (p_G.z() < config_.z_min || p_G.z() > config_.z_max) continue;
    const double gx = (p_G.x() - x0_) * inv_cell;
    const double gy = (p_G.y() - y0_) * inv_cell;
    if (gx < 0.0 || gy < 0.0 || gx >= nx_ || gy >= ny_) continue;
    const std::size_t i = Index(static_cast<int>(gx), static_cast<int>(gy));
    sums_[i] += p_G.z();
    ++counts_[i];
    ++points_in_patch_;
  }
  for (std::size_t i = 0; i < heights_.size(); ++i) {
    const bool ok = counts_[i] >= config_.min_points;
    state_[i] = ok ? DemCell::kMeasured : DemCell::kEmpty;
    heights_[i] = ok ? sums_[i] / counts_[i] : 0.0;
  }

  // Fill small holes from measured neighbours only, so fills never propagate.
  for (int iy = 0; iy < ny_; ++iy) {
    for (int ix = 0; ix < nx_; ++ix) {
      if (state_[Index(ix, iy)] != DemCell::kEmpty) continue;
      int n = 0;
      double sum = 0.0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx;
          const int jy = iy + dy;
          if (jx < 0 || jy < 0 || jx >= nx_ || jy >= ny_) continue;
          if (state_[Index(jx, jy)] != DemCell::kMeasured) continue;
          ++n;
          sum += heights_[Index(jx, jy)];
        }
      }
      if (n >= config_.fill_min_neighbours) {
        heights_[Index(ix, iy)] = sum / n;
        state_[Index(ix, iy)] = DemCell::kFilled;
      }
    }
  }
  UpdateFractions();
}

void Dem::UpdateFractions() {
  std::size_t measured = 0;
  std::size_t filled = 0;
  for (const DemCell s : state_) {
    measured += s == DemCell::kMeasured ? 1 : 0;
    filled += s == DemCell::kFilled ? 1 : 0;
  }
  const auto n = static_cast<double>(state_.size());
  measured_fraction_ = static_cast<double>(measured) / n;
  valid_fraction_ = static_cast<double>(measured + filled) / n;
}

}  // namespace weaver::perception
