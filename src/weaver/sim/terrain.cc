#include "weaver/sim/terrain.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "weaver/common/check.h"
#include "weaver/sim/hfield.h"
#include "weaver/sim/scenario.h"

namespace weaver::sim {
namespace {

/// Uniform in [0, 1) from the raw 32-bit output (std::mt19937 is specified by the standard, the
/// distributions are not, so this keeps terrains identical across standard libraries).
double Uniform01(std::mt19937& rng) { return static_cast<double>(rng()) * 0x1p-32; }

/// Grid index range [begin, end) of the samples whose coordinate lies in [lo, hi).
struct IndexRange {
  int begin = 0;
  int end = 0;
};
IndexRange SamplesIn(double lo, double hi, double origin, double spacing, int count) {
  // A small tolerance keeps samples that sit exactly on a boundary on the same side every time.
  constexpr double kEps = 1e-9;
  IndexRange r;
  r.begin = std::clamp(static_cast<int>(std::ceil((lo - origin) / spacing - kEps)), 0, count);
  r.end = std::clamp(static_cast<int>(std::ceil((hi - origin) / spacing - kEps)), 0, count);
  return r;
}

double SmoothStep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

void FillSlope(const SegmentSpec& s, double x_begin, const IndexRange& cols, Heightfield* hf) {
  const double rise = std::tan(s.angle_deg * kPi / 180.0);
  const double x_end = x_begin + s.length;
  const double twist = std::min(kCrossTwistLength, s.length / 3.0);
  for (int c = cols.begin; c < cols.end; ++c) {
    const double x = hf->x_min + c * hf->spacing;
    const double u = std::clamp(x - x_begin, 0.0, s.length);  // along the segment
    for (int r = 0; r < hf->rows; ++r) {
      double z = 0.0;
      switch (s.profile) {
        case SlopeProfile::kRidge:
          z = rise * std::max(0.0, std::min(x - x_begin, x_end - x));
          break;
        case SlopeProfile::kUp:
          z = rise * u;
          break;
        case SlopeProfile::kDown:
          z = -rise * u;
          break;
        case SlopeProfile::kCross: {
          // The inclination angle itself ramps in and out, so the ground stays continuous.
          const double share = std::clamp(std::min(u, s.length - u) / twist, 0.0, 1.0);
          z = std::tan(share * s.angle_deg * kPi / 180.0) * (hf->y_min + r * hf->spacing);
          break;
        }
      }
      hf->heights[r * hf->cols + c] = z;
    }
  }
}

// Height of the ground at the end of a segment relative to its start: where the next segment
// continues [m].
double EndHeight(const SegmentSpec& s) {
  if (s.type != SegmentType::kSlope) return 0.0;
  const double drop = std::tan(s.angle_deg * kPi / 180.0) * s.length;
  if (s.profile == SlopeProfile::kUp) return drop;
  if (s.profile == SlopeProfile::kDown) return -drop;
  return 0.0;
}

// Raises a segment's columns (all rows, margins included) by `base` [m].
void AddBase(const IndexRange& cols, double base, Heightfield* hf) {
  if (base == 0.0) return;
  for (int r = 0; r < hf->rows; ++r) {
    for (int c = cols.begin; c < cols.end; ++c) hf->heights[r * hf->cols + c] += base;
  }
}

/// Block heights of a blocks segment, bx along x (nx blocks), by along y (ny), row-major by
/// by. Random per stream; see BuildTerrain in terrain.h for the rules.
std::vector<double> DrawBlockHeights(int nx, int ny, double max_height, double max_step,
                                     std::mt19937& rng) {
  // The peak block, max_height high, where the floor at both ends is far enough away for the
  // step bound to reach it: at least ceil(max_height / max_step) blocks from either end.
  const int reach = static_cast<int>(std::ceil(max_height / max_step - 1e-9));
  const int lo = std::min(reach - 1, nx - 1);
  const int hi = std::max(nx - reach, lo);
  const int peak_x = std::min(lo + static_cast<int>(Uniform01(rng) * (hi - lo + 1)), hi);
  const int peak_y = std::min(static_cast<int>(Uniform01(rng) * ny), ny - 1);
  std::vector<double> block(static_cast<std::size_t>(nx * ny), 0.0);
  // Raster order: each block is uniform over what its already drawn neighbours (left, below),
  // the floor at both ends and the peak allow. The intervals overlap pairwise by construction,
  // so their intersection is never empty (1-D Helly).
  for (int bx = 0; bx < nx; ++bx) {
    for (int by = 0; by < ny; ++by) {
      double low = 0.0;
      double high = max_height;
      high = std::min(high, max_step * (bx + 1));
      high = std::min(high, max_step * (nx - bx));
      const int to_peak = std::abs(bx - peak_x) + std::abs(by - peak_y);
      low = std::max(low, max_height - max_step * to_peak);
      if (bx > 0) {
        const double left = block[static_cast<std::size_t>(by * nx + bx - 1)];
        low = std::max(low, left - max_step);
        high = std::min(high, left + max_step);
      }
      if (by > 0) {
        const double below = block[static_cast<std::size_t>((by - 1) * nx + bx)];
        low = std::max(low, below - max_step);
        high = std::min(high, below + max_step);
      }
      const double u = Uniform01(rng);
      double& h = block[static_cast<std::size_t>(by * nx + bx)];
      h = to_peak == 0 ? max_height : low + u * std::max(high - low, 0.0);
    }
  }
  return block;
}

void FillBlocks(const SegmentSpec& s, double x_begin, double width, const IndexRange& cols,
                const IndexRange& rows, std::mt19937& rng, Heightfield* hf) {
  const int nx = std::max(1, static_cast<int>(std::ceil(s.length / s.block_size - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil(width / s.block_size - 1e-9)));
  const double max_step = s.max_step > 0.0 ? s.max_step : s.max_height;
  const std::vector<double> block = DrawBlockHeights(nx, ny, s.max_height, max_step, rng);
  const double y_begin = -0.5 * width;
  for (int r = rows.begin; r < rows.end; ++r) {
    const double y = hf->y_min + r * hf->spacing;
    const int by = std::clamp(static_cast<int>((y - y_begin) / s.block_size), 0, ny - 1);
    for (int c = cols.begin; c < cols.end; ++c) {
      const double x = hf->x_min + c * hf->spacing;
      const int bx = std::clamp(static_cast<int>((x - x_begin) / s.block_size), 0, nx - 1);
      hf->heights[r * hf->cols + c] = block[static_cast<std::size_t>(by * nx + bx)];
    }
  }
}

void FillRough(const SegmentSpec& s, double x_begin, double width, const IndexRange& cols,
               const IndexRange& rows, std::mt19937& rng, Heightfield* hf) {
  const int nc = cols.end - cols.begin;
  const int nr = rows.end - rows.begin;
  if (nc <= 0 || nr <= 0) return;
  std::vector<double> f(static_cast<std::size_t>(nc * nr), 0.0);
  const double sigma = 0.5 * s.feature_size;
  const double reach = 3.0 * sigma;
  // Bump centres also fall a little outside the segment so its borders are as rough as its middle.
  const double area = (s.length + 2.0 * sigma) * (width + 2.0 * sigma);
  const int bumps =
      std::max(1, static_cast<int>(std::ceil(3.0 * area / (s.feature_size * s.feature_size))));
  for (int b = 0; b < bumps; ++b) {
    const double cx = x_begin - sigma + (s.length + 2.0 * sigma) * Uniform01(rng);
    const double cy = -0.5 * width - sigma + (width + 2.0 * sigma) * Uniform01(rng);
    const double amp = 2.0 * Uniform01(rng) - 1.0;
    const IndexRange bc = SamplesIn(cx - reach, cx + reach, hf->x_min, hf->spacing, hf->cols);
    const IndexRange br = SamplesIn(cy - reach, cy + reach, hf->y_min, hf->spacing, hf->rows);
    for (int r = std::max(br.begin, rows.begin); r < std::min(br.end, rows.end); ++r) {
      const double dy = hf->y_min + r * hf->spacing - cy;
      for (int c = std::max(bc.begin, cols.begin); c < std::min(bc.end, cols.end); ++c) {
        const double dx = hf->x_min + c * hf->spacing - cx;
        f[static_cast<std::size_t>((r - rows.begin) * nc + (c - cols.begin))] +=
            amp * std::exp(-(dx * dx + dy * dy) / (2.0 * sigma * sigma));
      }
    }
  }
  // Normalise to [0, 1], fade to 0 towards both segment ends (no steps onto the neighbours),
  // then rescale so that max - min over the segment is exactly max_height.
  const auto [lo_it, hi_it] = std::minmax_element(f.begin(), f.end());
  const double lo = *lo_it;
  const double span = std::max(*hi_it - lo, 1e-12);
  const double x_end = x_begin + s.length;
  const double fade = std::min(s.feature_size, 0.5 * s.length);
  for (int r = 0; r < nr; ++r) {
    for (int c = 0; c < nc; ++c) {
      const double x = hf->x_min + (c + cols.begin) * hf->spacing;
      const double w = SmoothStep(std::min(x - x_begin, x_end - x) / fade);
      double& v = f[static_cast<std::size_t>(r * nc + c)];
      v = w * (v - lo) / span;
    }
  }
  const auto [g_lo, g_hi] = std::minmax_element(f.begin(), f.end());
  const double g_min = *g_lo;
  const double scale = s.max_height / std::max(*g_hi - g_min, 1e-12);
  for (int r = 0; r < nr; ++r) {
    for (int c = 0; c < nc; ++c) {
      hf->heights[(r + rows.begin) * hf->cols + (c + cols.begin)] =
          scale * (f[static_cast<std::size_t>(r * nc + c)] - g_min);
    }
  }
}

/// Max height difference and RMS distance from the least-squares plane z = a + b x + c y of the
/// samples in the given ranges.
void MeasureRelief(const Heightfield& hf, const IndexRange& cols, const IndexRange& rows,
                   bool from_floor, double floor, SegmentInfo* info) {
  // Blocks stand on the floor at z = floor: their height difference is measured from it.
  double z_min = from_floor ? floor : std::numeric_limits<double>::infinity();
  double z_max = -z_min;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atz = Eigen::Vector3d::Zero();
  // Coordinates relative to the segment centre keep the normal equations well conditioned.
  const double x0 = hf.x_min + 0.5 * (cols.begin + cols.end - 1) * hf.spacing;
  const double y0 = hf.y_min + 0.5 * (rows.begin + rows.end - 1) * hf.spacing;
  for (int r = rows.begin; r < rows.end; ++r) {
    for (int c = cols.begin; c < cols.end; ++c) {
      const double z = hf.heights[r * hf.cols + c];
      z_min = std::min(z_min, z);
      z_max = std::max(z_max, z);
      const Eigen::Vector3d a(1.0, hf.x_min + c * hf.spacing - x0, hf.y_min + r * hf.spacing - y0);
      ata += a * a.transpose();
      atz += a * z;
    }
  }
  const int n = (cols.end - cols.begin) * (rows.end - rows.begin);
  if (n <= 0) return;
  info->max_height = z_max - z_min;
  const Eigen::Vector3d plane = ata.ldlt().solve(atz);
  double sum_sq = 0.0;
  for (int r = rows.begin; r < rows.end; ++r) {
    for (int c = cols.begin; c < cols.end; ++c) {
      const Eigen::Vector3d a(1.0, hf.x_min + c * hf.spacing - x0, hf.y_min + r * hf.spacing - y0);
      const double e = hf.heights[r * hf.cols + c] - a.dot(plane);
      sum_sq += e * e;
    }
  }
  info->roughness = std::sqrt(sum_sq / n);
}

}  // namespace

double Heightfield::HeightAt(double x, double y) const {
  if (rows <= 0 || cols <= 0) return 0.0;
  const double u = std::clamp((x - x_min) / spacing, 0.0, static_cast<double>(cols - 1));
  const double v = std::clamp((y - y_min) / spacing, 0.0, static_cast<double>(rows - 1));
  const int c = std::min(static_cast<int>(u), std::max(cols - 2, 0));
  const int r = std::min(static_cast<int>(v), std::max(rows - 2, 0));
  const int c1 = std::min(c + 1, cols - 1);
  const int r1 = std::min(r + 1, rows - 1);
  const double tu = u - c;
  const double tv = v - r;
  const double z00 = heights[r * cols + c];
  const double z01 = heights[r * cols + c1];
  const double z10 = heights[r1 * cols + c];
  const double z11 = heights[r1 * cols + c1];
  return (1 - tv) * ((1 - tu) * z00 + tu * z01) + tv * ((1 - tu) * z10 + tu * z11);
}

double Heightfield::MinHeight() const {
  return heights.empty() ? 0.0 : *std::min_element(heights.begin(), heights.end());
}

double Heightfield::MaxHeight() const {
  return heights.empty() ? 0.0 : *std::max_element(heights.begin(), heights.end());
}

int Terrain::SegmentAt(double x) const {
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const bool last = i + 1 == segments.size();
    if (x >= segments[i].x_begin && (x < segments[i].x_end || (last && x == segments[i].x_end))) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

const GrassPatch* Terrain::GrassAt(double x) const {
  for (const auto& g : grass) {
    if (x >= g.x_begin && x < g.x_end) return &g;
  }
  return nullptr;
}

namespace {

/// The loose stones of one segment (see BuildTerrain in terrain.h).
void PlaceStones(const SegmentSpec& s, double x_begin, double width, std::mt19937& rng,
                 const Heightfield& hf, std::vector<Stone>* stones) {
  const StonesSpec& st = *s.stones;
  const int count = static_cast<int>(std::lround(st.density * s.length * width));
  const double margin = 0.5 * st.size_max * std::sqrt(2.0);
  if (s.length <= 2.0 * margin || width <= 2.0 * margin) return;
  for (int k = 0; k < count; ++k) {
    Stone stone;
    for (int a = 0; a < 3; ++a) {
      stone.half_size[a] = 0.5 * (st.size_min + (st.size_max - st.size_min) * Uniform01(rng));
    }
    stone.yaw = 2.0 * kPi * Uniform01(rng);
    const double x = x_begin + margin + (s.length - 2.0 * margin) * Uniform01(rng);
    const double y = -0.5 * width + margin + (width - 2.0 * margin) * Uniform01(rng);
    // Highest relief under the footprint (its circumscribed square), sampled on the grid.
    double z = -1e9;
    for (double dx = -margin; dx <= margin + 1e-9; dx += hf.spacing) {
      for (double dy = -margin; dy <= margin + 1e-9; dy += hf.spacing) {
        z = std::max(z, hf.HeightAt(x + dx, y + dy));
      }
    }
    stone.p_W = Vec3(x, y, z + stone.half_size.z() + 0.002);
    stone.mass = st.rock_density * (4.0 / 3.0) * kPi * stone.half_size.prod();  // ellipsoid
    stone.friction = s.friction;
    stones->push_back(stone);
  }
}

}  // namespace

Terrain BuildTerrain(const Scenario& scenario, double spacing,
                     std::optional<std::uint32_t> terrain_seed) {
  if (!(spacing >= 0.002 && spacing <= 0.1)) {
    throw std::invalid_argument("BuildTerrain: spacing " + std::to_string(spacing) +
                                " m is outside [0.002, 0.1] m");
  }
  Terrain t;
  t.name = scenario.name;
  t.width = scenario.width;
  t.waypoints = scenario.waypoints;
  t.seed = terrain_seed.value_or(scenario.seed);
  t.seed_from_run = terrain_seed.has_value();
  Heightfield& hf = t.hfield;
  hf.spacing = spacing;
  hf.x_min = -kCourseMarginX;
  hf.y_min = -(0.5 * scenario.width + kCourseMarginY);
  hf.cols = static_cast<int>(std::ceil((scenario.length() + 2.0 * kCourseMarginX) / spacing)) + 1;
  hf.rows = static_cast<int>(std::ceil((scenario.width + 2.0 * kCourseMarginY) / spacing)) + 1;
  hf.heights.assign(static_cast<std::size_t>(hf.rows * hf.cols), 0.0);

  const IndexRange course_rows =
      SamplesIn(-0.5 * scenario.width, 0.5 * scenario.width + 1e-9, hf.y_min, spacing, hf.rows);
  double x = 0.0;
  double base = 0.0;  // ground height the segment starts from (up and down slopes move it)
  for (std::size_t i = 0; i < scenario.segments.size(); ++i) {
    const SegmentSpec& s = scenario.segments[i];
    const IndexRange cols = SamplesIn(x, x + s.length, hf.x_min, spacing, hf.cols);
    // One stream per segment: editing a segment does not change the others.
    std::seed_seq seq{t.seed, static_cast<std::uint32_t>(i)};
    std::mt19937 rng(seq);
    switch (s.type) {
      case SegmentType::kFlat:
        break;
      case SegmentType::kSlope:
        FillSlope(s, x, cols, &hf);
        break;
      case SegmentType::kBlocks:
        FillBlocks(s, x, scenario.width, cols, course_rows, rng, &hf);
        break;
      case SegmentType::kRough:
        FillRough(s, x, scenario.width, cols, course_rows, rng, &hf);
        break;
    }
    AddBase(cols, base, &hf);
    if (s.stones) {
      std::seed_seq stone_seq{t.seed, static_cast<std::uint32_t>(i), 0x570e5u};
      std::mt19937 stone_rng(stone_seq);
      PlaceStones(s, x, scenario.width, stone_rng, hf, &t.stones);
    }
    SegmentInfo info;
    info.name = s.name;
    info.type = SegmentTypeName(s.type);
    info.x_begin = x;
    info.x_end = x + s.length;
    info.friction = s.friction;
    info.has_grass = s.grass.has_value();
    MeasureRelief(hf, cols, course_rows, s.type == SegmentType::kBlocks, base, &info);
    t.segments.push_back(info);
    if (s.grass) {
      t.grass.push_back({info.x_begin, info.x_end, s.grass->height, s.grass->density, s.grass->drag,
                         s.grass->stem_rigidity, s.grass->slip_angle_deg * kPi / 180.0});
    }
    x += s.length;
    base += EndHeight(s);
  }
  // The margin past the end continues at the height the course ends at.
  AddBase(SamplesIn(x, hf.x_min + hf.cols * spacing, hf.x_min, spacing, hf.cols), base, &hf);
  return t;
}

HfieldPlacement PlaceHeightfield(const Heightfield& hf) {
  // MuJoCo needs a positive elevation even for a flat course.
  constexpr double kMinElevation = 1e-3;
  constexpr double kBase = 0.1;
  HfieldPlacement p;
  p.radius_x = 0.5 * (hf.cols - 1) * hf.spacing;
  p.radius_y = 0.5 * (hf.rows - 1) * hf.spacing;
  p.elevation_z = std::max(hf.MaxHeight() - hf.MinHeight(), kMinElevation);
  p.base_z = kBase;
  p.p_WG = Vec3(hf.x_min + p.radius_x, hf.y_min + p.radius_y, hf.MinHeight());
  return p;
}

std::string TerrainMaterialMjcf() {
  char buf[512];
  // Random light dots on a dark soil colour: enough texture for stereo block matching.
  std::snprintf(buf, sizeof(buf),
                "<texture name=\"%s\" type=\"2d\" builtin=\"flat\" width=\"%d\" "
                "height=\"%d\" rgb1=\"0.45 0.38 0.3\" rgb2=\"0.45 0.38 0.3\" mark=\"random\" "
                "random=\"0.25\" markrgb=\"0.95 0.92 0.85\"/>\n"
                "<material name=\"%s\" texture=\"%s\" texrepeat=\"%.3f %.3f\" "
                "texuniform=\"true\"/>\n",
                kTerrainTextureName, kTerrainTextureSize, kTerrainTextureSize, kTerrainMaterialName,
                kTerrainTextureName, kTerrainTexRepeat, kTerrainTexRepeat);
  return buf;
}

std::string HeightfieldAssetMjcf(const Terrain& terrain) {
  const HfieldPlacement p = PlaceHeightfield(terrain.hfield);
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "<hfield name=\"%s\" nrow=\"%d\" ncol=\"%d\" size=\"%.6f %.6f %.6f %.6f\"/>\n",
                kTerrainHfieldName, terrain.hfield.rows, terrain.hfield.cols, p.radius_x,
                p.radius_y, p.elevation_z, p.base_z);
  return buf + TerrainMaterialMjcf();
}

std::string HeightfieldGeomMjcf(const Terrain& terrain, const std::string& attributes) {
  const HfieldPlacement p = PlaceHeightfield(terrain.hfield);
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "<geom name=\"%s\" type=\"hfield\" hfield=\"%s\" material=\"%s\" "
                "pos=\"%.6f %.6f %.6f\" ",
                kTerrainHfieldName, kTerrainHfieldName, kTerrainMaterialName, p.p_WG.x(),
                p.p_WG.y(), p.p_WG.z());
  return std::string(buf) + attributes + "/>\n";
}

void FillHeightfield(const Terrain& terrain, mjModel* m, int hfield_id) {
  const Heightfield& hf = terrain.hfield;
  WEAVER_CHECK(hfield_id >= 0 && hfield_id < m->nhfield);
  WEAVER_CHECK(m->hfield_nrow[hfield_id] == hf.rows && m->hfield_ncol[hfield_id] == hf.cols);
  const HfieldPlacement p = PlaceHeightfield(hf);
  const double z0 = hf.MinHeight();
  float* data = m->hfield_data + m->hfield_adr[hfield_id];
  // Both grids are row-major with row 0 at the lowest y, so the samples copy one to one.
  for (std::size_t i = 0; i < hf.heights.size(); ++i) {
    data[i] = static_cast<float>((hf.heights[i] - z0) / p.elevation_z);
  }
}

}  // namespace weaver::sim
