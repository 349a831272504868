#include "weaver/perception/terrain_features.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace weaver::perception {

namespace {

double Clamp01(double value) {
  if (!std::isfinite(value)) return 0.0;
  return std::clamp(value, 0.0, 1.0);
}

// The q-quantile of the first m values of `buffer` (reorders them).
double Quantile(std::vector<double>& buffer, std::size_t m, double q) {
  if (m == 0) return 0.0;
  const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(m - 1)));
  auto begin = buffer.begin();
  std::nth_element(begin, begin + static_cast<std::ptrdiff_t>(k),
                   begin + static_cast<std::ptrdiff_t>(m));
  return buffer[k];
}

}  // namespace

double RoughnessParameter(const TerrainFeatures& features, const TerrainParameterWeights& w) {
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) sum += w.a[i] * w.k[i] * features.f[i];
  return Clamp01(sum / w.r_e_max);
}

double StepHeightParameter(const TerrainFeatures& features, const TerrainParameterWeights& w) {
  const double step = w.a[5] * w.k[5] * features.f[5];
  const double plateaus = w.a[6] * w.k[6] * features.f[3] * features.f[6];
  return Clamp01((step + plateaus) / w.h_e_max);
}

TerrainFeatureExtractor::TerrainFeatureExtractor(const TerrainFeatureConfig& config,
                                                 const DemConfig& dem_config)
    : config_(config) {
  const Dem sizing(dem_config);
  Resize(static_cast<std::size_t>(sizing.nx()) * static_cast<std::size_t>(sizing.ny()));
}

void TerrainFeatureExtractor::Resize(std::size_t n) {
  residual_.assign(n, 0.0);
  slope_.assign(n, 0.0);
  scratch_.assign(n, 0.0);
  planar_.assign(n, 0);
  near_step_.assign(n, 0);
  component_.assign(n, -1);
  stack_.assign(n, 0);
}

TerrainFeatures TerrainFeatureExtractor::Compute(const Dem& dem) {
  TerrainFeatures out;
  const int nx = dem.nx();
  const int ny = dem.ny();
  const auto n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  if (residual_.size() != n) Resize(n);
  const double c = dem.cell_size();
  auto at = [nx](int ix, int iy) { return static_cast<std::size_t>(iy) * nx + ix; };
  auto usable = [&dem, nx, ny](int ix, int iy) {
    return ix >= 0 && iy >= 0 && ix < nx && iy < ny && dem.usable(ix, iy);
  };

  // Least-squares plane z = c0 + c1 x + c2 y, about the patch centre for conditioning.
  const double xm = 0.5 * (dem.x(0) + dem.x(nx - 1));
  const double ym = 0.5 * (dem.y(0) + dem.y(ny - 1));
  Mat3 normal = Mat3::Zero();
  Vec3 rhs = Vec3::Zero();
  int m = 0;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      if (!dem.usable(ix, iy)) continue;
      const Vec3 a(1.0, dem.x(ix) - xm, dem.y(iy) - ym);
      normal += a * a.transpose();
      rhs += a * dem.height(ix, iy);
      ++m;
    }
  }
  out.usable_cells = m;
  const double needed = std::max(3.0, config_.min_usable_fraction * static_cast<double>(n));
  if (static_cast<double>(m) < needed) return out;
  Vec3 coef = normal.ldlt().solve(rhs);
  if (!coef.allFinite() || normal.determinant() < 1e-12 * std::pow(normal(0, 0), 3)) {
    // Collinear cells: no slope can be told, keep the mean height.
    coef = Vec3(rhs(0) / normal(0, 0), 0.0, 0.0);
  }
  out.plane_coefficients = Vec3(coef(0) - coef(1) * xm - coef(2) * ym, coef(1), coef(2));
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      residual_[at(ix, iy)] = dem.usable(ix, iy)
                                  ? dem.height(ix, iy) - (coef(0) + coef(1) * (dem.x(ix) - xm) +
                                                          coef(2) * (dem.y(iy) - ym))
                                  : 0.0;
    }
  }
  out.f[1] = std::atan(std::hypot(coef(1), coef(2)));

  // f_e1: mean absolute residual (the Ra roughness of surface metrology).
  {
    double sum = 0.0;
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        if (dem.usable(ix, iy)) sum += std::abs(residual_[at(ix, iy)]);
      }
    }
    out.f[0] = sum / m;
  }

  // f_e3 and f_e5 from the local residual gradient.
  {
    auto derivative = [&](int ix, int iy, int dx, int dy, double* g) {
      const bool back = usable(ix - dx, iy - dy);
      const bool fwd = usable(ix + dx, iy + dy);
      const double r0 = residual_[at(ix, iy)];
      if (back && fwd) {
        *g = (residual_[at(ix + dx, iy + dy)] - residual_[at(ix - dx, iy - dy)]) / (2 * c);
      } else if (fwd) {
        *g = (residual_[at(ix + dx, iy + dy)] - r0) / c;
      } else if (back) {
        *g = (r0 - residual_[at(ix - dx, iy - dy)]) / c;
      } else {
        return false;
      }
      return true;
    };
    std::size_t k = 0;
    double rugosity = 0.0;
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        double gx = 0.0;
        double gy = 0.0;
        if (!usable(ix, iy) || !derivative(ix, iy, 1, 0, &gx) || !derivative(ix, iy, 0, 1, &gy))
          continue;
        const double g2 = gx * gx + gy * gy;
        slope_[k++] = std::atan(std::sqrt(g2));
        rugosity += std::sqrt(1.0 + g2) - 1.0;
      }
    }
    out.f[2] = Quantile(slope_, k, config_.slope_quantile);
    out.f[4] = k > 0 ? rugosity / static_cast<double>(k) : 0.0;
  }

  // f_e7: step edges between 4-adjacent cells; their cells seed the "near a step" mask.
  std::fill(near_step_.begin(), near_step_.end(), 0);
  {
    const double step = c * std::tan(config_.step_angle);
    int edges = 0;
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        if (!usable(ix, iy)) continue;
        const double r0 = residual_[at(ix, iy)];
        if (usable(ix + 1, iy) && std::abs(residual_[at(ix + 1, iy)] - r0) > step) {
          ++edges;
          near_step_[at(ix, iy)] = near_step_[at(ix + 1, iy)] = 1;
        }
        if (usable(ix, iy + 1) && std::abs(residual_[at(ix, iy + 1)] - r0) > step) {
          ++edges;
          near_step_[at(ix, iy)] = near_step_[at(ix, iy + 1)] = 1;
        }
      }
    }
    out.f[6] = edges / std::sqrt(static_cast<double>(nx) * ny);
  }

  // Grow the step mask by two cells (values 2 and 3 mark the two grown rings).
  for (int pass = 0; pass < 2; ++pass) {
    const std::uint8_t mark = static_cast<std::uint8_t>(pass + 2);
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        if (near_step_[at(ix, iy)] != 0) continue;
        bool touch = false;
        for (int dy = -1; dy <= 1 && !touch; ++dy) {
          for (int dx = -1; dx <= 1 && !touch; ++dx) {
            const int jx = ix + dx;
            const int jy = iy + dy;
            if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
            const std::uint8_t s = near_step_[at(jx, jy)];
            touch = s != 0 && s != mark;
          }
        }
        if (touch) near_step_[at(ix, iy)] = mark;
      }
    }
  }

  // f_e4: planar cells (all second differences small), grouped into 8-connected regions.
  {
    for (int iy = 0; iy < ny; ++iy) {
      for (int ix = 0; ix < nx; ++ix) {
        bool planar = usable(ix, iy);
        for (int dy = -1; dy <= 1 && planar; ++dy) {
          for (int dx = -1; dx <= 1 && planar; ++dx) planar = usable(ix + dx, iy + dy);
        }
        if (planar) {
          const double z2 = 2.0 * dem.height(ix, iy);
          constexpr int kDirs[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
          for (const auto& d : kDirs) {
            const double second =
                dem.height(ix + d[0], iy + d[1]) + dem.height(ix - d[0], iy - d[1]) - z2;
            planar = planar && std::abs(second) <= config_.planar_tolerance;
          }
        }
        planar_[at(ix, iy)] = planar ? 1 : 0;
      }
    }
    std::fill(component_.begin(), component_.end(), -1);
    int planar_bordered_cells = 0;
    int label = 0;
    for (std::size_t seed = 0; seed < n; ++seed) {
      if (planar_[seed] == 0 || component_[seed] >= 0) continue;
      int top = 0;
      int size = 0;
      bool bordered = false;
      stack_[top++] = static_cast<int>(seed);
      component_[seed] = label;
      while (top > 0) {
        const int i = stack_[--top];
        ++size;
        bordered = bordered || near_step_[i] != 0;
        const int ix = i % nx;
        const int iy = i / nx;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int jx = ix + dx;
            const int jy = iy + dy;
            if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
            const std::size_t j = at(jx, jy);
            if (planar_[j] == 0 || component_[j] >= 0) continue;
            component_[j] = label;
            stack_[top++] = static_cast<int>(j);
          }
        }
      }
      if (bordered) planar_bordered_cells += size;
      ++label;
    }
    out.f[3] = planar_bordered_cells * c * c;
  }

  // f_e6: robust range of the residual heights.
  {
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (dem.usable(static_cast<int>(i % nx), static_cast<int>(i / nx)))
        scratch_[k++] = residual_[i];
    }
    const double q = config_.height_quantile;
    const double low = Quantile(scratch_, k, q);
    const double high = Quantile(scratch_, k, 1.0 - q);
    out.f[5] = std::max(0.0, high - low);
  }
  out.ok = true;
  return out;
}

}  // namespace weaver::perception
