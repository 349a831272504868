#include "weaver/perception/terrain_map.h"

#include <algorithm>
#include <cmath>

namespace weaver::perception {

namespace {

// Index of the cell containing grid coordinate t (in cells), clamped to [-1, n] so that far
// away or huge inputs cannot overflow the integer conversion.
int ClampedCell(double t, int n) {
  return static_cast<int>(std::clamp(std::floor(t), -1.0, static_cast<double>(n)));
}

}  // namespace

TerrainMap::TerrainMap(const TerrainMapConfig& config) : config_(config) {
  nx_ = std::max(1, static_cast<int>(std::ceil(config.length / config.cell_size)));
  ny_ = std::max(1, static_cast<int>(std::ceil(config.width / config.cell_size)));
  const auto n = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  r_e_.assign(n, 0.0f);
  h_e_.assign(n, 0.0f);
  known_.assign(n, 0);
}

void TerrainMap::Clear() {
  std::fill(r_e_.begin(), r_e_.end(), 0.0f);
  std::fill(h_e_.begin(), h_e_.end(), 0.0f);
  std::fill(known_.begin(), known_.end(), 0);
}

Vec2 TerrainMap::CellCentre(int ix, int iy) const {
  return {config_.x_min + (ix + 0.5) * config_.cell_size,
          config_.y_min + (iy + 0.5) * config_.cell_size};
}

int TerrainMap::Update(const PatchFootprint& patch, double r_e, double h_e) {
  if (!std::isfinite(r_e) || !std::isfinite(h_e) || !patch.centre_W.allFinite() ||
      !std::isfinite(patch.yaw)) {
    return 0;
  }
  const double c = std::cos(patch.yaw);
  const double s = std::sin(patch.yaw);
  // Axis-aligned bounds of the rotated rectangle, in cell indices.
  const double ex = std::abs(c) * patch.half_length + std::abs(s) * patch.half_width;
  const double ey = std::abs(s) * patch.half_length + std::abs(c) * patch.half_width;
  const double inv = 1.0 / config_.cell_size;
  const int ix0 = std::max(0, ClampedCell((patch.centre_W.x() - ex - config_.x_min) * inv, nx_));
  const int ix1 =
      std::min(nx_ - 1, ClampedCell((patch.centre_W.x() + ex - config_.x_min) * inv, nx_));
  const int iy0 = std::max(0, ClampedCell((patch.centre_W.y() - ey - config_.y_min) * inv, ny_));
  const int iy1 =
      std::min(ny_ - 1, ClampedCell((patch.centre_W.y() + ey - config_.y_min) * inv, ny_));
  const auto r = static_cast<float>(std::clamp(r_e, 0.0, 1.0));
  const auto h = static_cast<float>(std::clamp(h_e, 0.0, 1.0));
  const auto blend = static_cast<float>(config_.blend);
  int written = 0;
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      // Cell centre in the patch frame (x along the heading).
      const Vec2 d = CellCentre(ix, iy) - patch.centre_W;
      const double along = c * d.x() + s * d.y();
      const double across = -s * d.x() + c * d.y();
      if (std::abs(along) > patch.half_length || std::abs(across) > patch.half_width) continue;
      const std::size_t i = Index(ix, iy);
      if (known_[i] != 0) {
        r_e_[i] += blend * (r - r_e_[i]);
        h_e_[i] += blend * (h - h_e_[i]);
      } else {
        r_e_[i] = r;
        h_e_[i] = h;
        known_[i] = 1;
      }
      ++written;
    }
  }
  return written;
}

TerrainQuery TerrainMap::QueryMax(const Vec2& p_W, double radius) const {
  TerrainQuery q;
  if (!p_W.allFinite() || !(radius >= 0.0)) return q;
  const double inv = 1.0 / config_.cell_size;
  const int ix0 = std::max(0, ClampedCell((p_W.x() - radius - config_.x_min) * inv, nx_));
  const int ix1 = std::min(nx_ - 1, ClampedCell((p_W.x() + radius - config_.x_min) * inv, nx_));
  const int iy0 = std::max(0, ClampedCell((p_W.y() - radius - config_.y_min) * inv, ny_));
  const int iy1 = std::min(ny_ - 1, ClampedCell((p_W.y() + radius - config_.y_min) * inv, ny_));
  const double r2 = radius * radius;
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      const std::size_t i = Index(ix, iy);
      if (known_[i] == 0 || (CellCentre(ix, iy) - p_W).squaredNorm() > r2) continue;
      q.r_e = std::max(q.r_e, static_cast<double>(r_e_[i]));
      q.h_e = std::max(q.h_e, static_cast<double>(h_e_[i]));
      q.known = true;
      ++q.cells;
    }
  }
  return q;
}

}  // namespace weaver::perception
