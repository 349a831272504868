#include "weaver/sim/terrain.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "weaver/sim/hfield.h"
#include "weaver/sim/mjcf.h"
#include "weaver/sim/scenario.h"

namespace weaver::sim {
namespace {

// Blocks are pinned to max_height exactly; the task allows 1 mm.
constexpr double kBlockHeightTol = 1e-3;
// Rough relief is rescaled to max_height exactly; only rounding remains.
constexpr double kRoughHeightTol = 1e-9;
// Bilinear interpolation reproduces grid samples up to rounding.
constexpr double kGridTol = 1e-12;

const Terrain& Testbed() {
  static const Terrain t = BuildTerrain(LoadScenario("testbed"));
  return t;
}

TEST(Terrain, SegmentsMatchScenario) {
  const Scenario s = LoadScenario("testbed");
  const Terrain& t = Testbed();
  ASSERT_EQ(t.segments.size(), s.segments.size());
  double x = 0.0;
  for (std::size_t i = 0; i < s.segments.size(); ++i) {
    EXPECT_NEAR(t.segments[i].x_begin, x, 1e-9);
    x += s.segments[i].length;
    EXPECT_NEAR(t.segments[i].x_end, x, 1e-9);
    EXPECT_EQ(t.segments[i].name, s.segments[i].name);
    EXPECT_EQ(t.segments[i].type, SegmentTypeName(s.segments[i].type));
  }
  EXPECT_NEAR(t.length(), 8.6, 1e-9);
  EXPECT_EQ(t.waypoints.size(), 2u);
}

TEST(Terrain, ReliefHeightsMatchScenario) {
  const Terrain& t = Testbed();
  EXPECT_NEAR(t.segments[2].max_height, 0.226, kBlockHeightTol);  // C blocks
  EXPECT_NEAR(t.segments[3].max_height, 0.056, kRoughHeightTol);  // D
  EXPECT_NEAR(t.segments[4].max_height, 0.022, kRoughHeightTol);  // E
  EXPECT_NEAR(t.segments[5].max_height, 0.144, kRoughHeightTol);  // F
  EXPECT_EQ(t.segments[0].max_height, 0.0);
  EXPECT_EQ(t.segments[0].roughness, 0.0);
  // Rougher segments have a larger RMS roughness.
  EXPECT_GT(t.segments[5].roughness, t.segments[3].roughness);
  EXPECT_GT(t.segments[3].roughness, t.segments[4].roughness);
  EXPECT_GT(t.segments[4].roughness, 0.0);
}

/// Heights at the centres of the blocks of segment `c` (block_size grid), bx-major.
std::vector<std::vector<double>> BlockCentres(const Terrain& t, const SegmentInfo& c,
                                              double block_size) {
  std::vector<std::vector<double>> z;
  for (double x = c.x_begin + 0.5 * block_size; x < c.x_end; x += block_size) {
    z.emplace_back();
    for (double y = -0.5 * t.width + 0.5 * block_size; y < 0.5 * t.width; y += block_size) {
      z.back().push_back(t.hfield.HeightAt(x, y));
    }
  }
  return z;
}

TEST(Terrain, BlocksReachMaxHeightWithBoundedNeighbourSteps) {
  const Scenario s = LoadScenario("testbed");
  const SegmentSpec& spec = s.segments[2];
  ASSERT_EQ(spec.type, SegmentType::kBlocks);
  ASSERT_NEAR(spec.max_step, 0.1318, 1e-12);
  for (std::uint32_t seed : {1u, 2u, 3u, 4u, 5u, 11u}) {
    const Terrain t = BuildTerrain(s, 0.01, seed);
    EXPECT_EQ(t.seed, seed);
    EXPECT_TRUE(t.seed_from_run);
    const SegmentInfo& c = t.segments[2];
    const auto z = BlockCentres(t, c, spec.block_size);
    double top = 0.0;
    for (std::size_t i = 0; i < z.size(); ++i) {
      for (std::size_t j = 0; j < z[i].size(); ++j) {
        top = std::max(top, z[i][j]);
        EXPECT_GE(z[i][j], 0.0);
        if (i > 0) {
          EXPECT_LE(std::abs(z[i][j] - z[i - 1][j]), spec.max_step + 1e-9) << seed;
        }
        if (j > 0) {
          EXPECT_LE(std::abs(z[i][j] - z[i][j - 1]), spec.max_step + 1e-9) << seed;
        }
      }
      // The first and last rows step up from the floor by at most max_step.
      if (i == 0 || i + 1 == z.size()) {
        for (double h : z[i]) EXPECT_LE(h, spec.max_step + 1e-9) << seed;
      }
    }
    EXPECT_NEAR(top, spec.max_height, 1e-12) << seed;
    EXPECT_NEAR(c.max_height, spec.max_height, 1e-12) << seed;
  }
}

TEST(Terrain, TerrainSeedsDifferAndAFixedSeedRepeats) {
  const Scenario s = LoadScenario("testbed");
  const Terrain a = BuildTerrain(s, 0.01, 21u);
  const Terrain b = BuildTerrain(s, 0.01, 22u);
  const Terrain a2 = BuildTerrain(s, 0.01, 21u);
  EXPECT_EQ(a.hfield.heights, a2.hfield.heights);
  EXPECT_NE(a.hfield.heights, b.hfield.heights);
  // Without a terrain seed the scenario's own seed is used and recorded.
  const Terrain d = BuildTerrain(s);
  EXPECT_EQ(d.seed, s.seed);
  EXPECT_FALSE(d.seed_from_run);
  EXPECT_EQ(d.hfield.heights, BuildTerrain(s, 0.01, s.seed).hfield.heights);
  // Every rough segment has the same max height difference whatever the seed.
  for (std::size_t i = 3; i <= 5; ++i) {
    EXPECT_NEAR(a.segments[i].max_height, b.segments[i].max_height, kRoughHeightTol);
  }
}

TEST(Terrain, LooseStonesLieOnTheirSegmentWithoutChangingTheRelief) {
  Scenario s = LoadScenario("testbed");
  const Terrain with = BuildTerrain(s, 0.01, 31u);
  Scenario bare = s;
  for (auto& seg : bare.segments) seg.stones.reset();
  const Terrain without = BuildTerrain(bare, 0.01, 31u);
  EXPECT_EQ(with.hfield.heights, without.hfield.heights);
  EXPECT_TRUE(without.stones.empty());
  std::size_t expected = 0;
  for (const auto& seg : s.segments) {
    if (seg.stones) expected += std::lround(seg.stones->density * seg.length * s.width);
  }
  ASSERT_GT(expected, 0u);
  EXPECT_EQ(with.stones.size(), expected);
  for (const Stone& st : with.stones) {
    const int seg = with.SegmentAt(st.p_W.x());
    ASSERT_GE(seg, 0);
    const StonesSpec& spec = *s.segments[static_cast<std::size_t>(seg)].stones;
    EXPECT_LE(std::abs(st.p_W.y()), 0.5 * s.width);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(2.0 * st.half_size[a], spec.size_min - 1e-12);
      EXPECT_LE(2.0 * st.half_size[a], spec.size_max + 1e-12);
    }
    // Resting above the relief under its centre, never buried.
    EXPECT_GT(st.p_W.z() - st.half_size.z(), with.hfield.HeightAt(st.p_W.x(), st.p_W.y()));
    EXPECT_NEAR(st.mass, spec.rock_density * 4.0 / 3.0 * kPi * st.half_size.prod(), 1e-12);
    EXPECT_DOUBLE_EQ(st.friction, with.segments[static_cast<std::size_t>(seg)].friction);
  }
  // Another terrain seed moves them.
  EXPECT_NE(BuildTerrain(s, 0.01, 32u).stones.front().p_W, with.stones.front().p_W);
}

TEST(Terrain, LooseGroundFrictionFromFrictionAngles) {
  const Terrain& t = Testbed();
  EXPECT_NEAR(t.segments[3].friction, std::tan(40.0 * kPi / 180.0), 0.005);  // D gravel
  EXPECT_NEAR(t.segments[4].friction, std::tan(30.0 * kPi / 180.0), 0.005);  // E sand
  EXPECT_NEAR(t.segments[5].friction, std::tan(40.0 * kPi / 180.0), 0.005);  // F gravel
}

TEST(Terrain, SlopeRisesThenFalls) {
  const Terrain& t = Testbed();
  const SegmentInfo& b = t.segments[1];
  const double rise = std::tan(10.0 * kPi / 180.0);
  const double mid = 0.5 * (b.x_begin + b.x_end);
  EXPECT_NEAR(t.hfield.HeightAt(mid, 0.0), rise * 0.5 * (b.x_end - b.x_begin), 1e-9);
  EXPECT_NEAR(t.hfield.HeightAt(b.x_begin + 0.3, 0.1), rise * 0.3, 1e-9);
  EXPECT_NEAR(t.hfield.HeightAt(b.x_end - 0.2, -0.2), rise * 0.2, 1e-9);
  EXPECT_NEAR(b.max_height, rise * 0.8, 1e-9);
}

// Up and down ramps move the ground level the course continues at; a cross slope inclines the
// ground across the course with a level centre line, twisting in and out without a step.
TEST(Terrain, SlopeProfilesUpDownAndCross) {
  const Scenario s = ParseScenario(R"(name: profiles
width: 0.9
seed: 1
waypoints: [[0, 0], [6, 0]]
segments:
  - {name: up, type: slope, profile: up, angle_deg: 20, length: 1.0}
  - {name: top, type: flat, length: 1.0, surface: wood}
  - {name: down, type: slope, profile: down, angle_deg: 20, length: 1.0}
  - {name: across, type: slope, profile: cross, angle_deg: 30, length: 1.5}
  - {name: after, type: flat, length: 1.0, surface: wood}
)",
                                   "profiles.yaml");
  const Terrain t = BuildTerrain(s);
  const Heightfield& h = t.hfield;
  const double rise = std::tan(20.0 * kPi / 180.0);
  EXPECT_NEAR(h.HeightAt(0.5, 0.2), 0.5 * rise, 1e-9);
  EXPECT_NEAR(h.HeightAt(1.5, -0.3), rise, 1e-9);  // the plateau continues at the top
  EXPECT_NEAR(h.HeightAt(2.25, 0.0), 0.75 * rise, 1e-9);
  EXPECT_NEAR(h.HeightAt(3.0 + 0.75, 0.0), 0.0, 1e-9);  // cross: centre line level
  EXPECT_NEAR(h.HeightAt(3.0 + 0.75, 0.3), std::tan(30.0 * kPi / 180.0) * 0.3, 1e-9);
  EXPECT_NEAR(h.HeightAt(3.0 + 0.75, -0.3), -std::tan(30.0 * kPi / 180.0) * 0.3, 1e-9);
  EXPECT_NEAR(h.HeightAt(5.0, 0.3), 0.0, 1e-9);
  EXPECT_NEAR(h.HeightAt(t.length() + 0.5, 0.0), 0.0, 1e-9);  // the end margin follows
  // No step anywhere: neighbouring samples along x differ by what a 60 deg incline gives over
  // one spacing at most (the twist of the cross slope is steepest at the far margins, ~46 deg).
  const double max_step = std::tan(60.0 * kPi / 180.0) * h.spacing;
  for (int r = 0; r < h.rows; ++r) {
    for (int c = 1; c < h.cols; ++c) {
      EXPECT_LE(std::abs(h.heights[r * h.cols + c] - h.heights[r * h.cols + c - 1]), max_step)
          << "row " << r << " col " << c;
      if (::testing::Test::HasFailure()) return;
    }
  }
}

TEST(Terrain, MarginsAreFlatAndCoverTheCourse) {
  const Terrain& t = Testbed();
  const Heightfield& h = t.hfield;
  EXPECT_LE(h.x_min, -kCourseMarginX + 1e-9);
  EXPECT_GE(h.x_min + (h.cols - 1) * h.spacing, t.length() + kCourseMarginX - 1e-9);
  EXPECT_LE(h.y_min, -0.5 * t.width - kCourseMarginY + 1e-9);
  EXPECT_EQ(h.HeightAt(-1.0, 0.0), 0.0);
  EXPECT_EQ(h.HeightAt(t.length() + 1.0, 0.0), 0.0);
  EXPECT_EQ(h.HeightAt(6.0, 0.5 * t.width + 0.2), 0.0);  // beside rough F
  EXPECT_GT(h.MaxHeight(), 0.2);
}

TEST(Terrain, DeterministicPerSeed) {
  Scenario s = LoadScenario("testbed");
  const Terrain a = BuildTerrain(s);
  EXPECT_EQ(a.hfield.heights, Testbed().hfield.heights);
  s.seed += 1;
  const Terrain b = BuildTerrain(s);
  EXPECT_NE(a.hfield.heights, b.hfield.heights);
  // Flat and slope segments do not depend on the seed.
  EXPECT_EQ(a.hfield.HeightAt(2.0, 0.1), b.hfield.HeightAt(2.0, 0.1));
}

TEST(Terrain, HeightAtInterpolatesGrid) {
  const Heightfield& h = Testbed().hfield;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> row(0, h.rows - 2);
  std::uniform_int_distribution<int> col(0, h.cols - 2);
  for (int k = 0; k < 500; ++k) {
    const int r = row(rng);
    const int c = col(rng);
    const double x = h.x_min + c * h.spacing;
    const double y = h.y_min + r * h.spacing;
    const double z00 = h.heights[r * h.cols + c];
    EXPECT_NEAR(h.HeightAt(x, y), z00, kGridTol);
    // Midpoint of a cell: mean of its four corners.
    const double mean =
        0.25 * (z00 + h.heights[r * h.cols + c + 1] + h.heights[(r + 1) * h.cols + c] +
                h.heights[(r + 1) * h.cols + c + 1]);
    EXPECT_NEAR(h.HeightAt(x + 0.5 * h.spacing, y + 0.5 * h.spacing), mean, kGridTol);
  }
  // Clamped outside the grid.
  EXPECT_EQ(h.HeightAt(-100.0, -100.0), h.heights[0]);
}

TEST(Terrain, SegmentAtAndGrassAt) {
  const Terrain& t = Testbed();
  EXPECT_EQ(t.SegmentAt(-0.1), -1);
  EXPECT_EQ(t.SegmentAt(0.0), 0);
  EXPECT_EQ(t.SegmentAt(t.segments[1].x_begin), 1);
  EXPECT_EQ(t.SegmentAt(8.6), 6);
  EXPECT_EQ(t.SegmentAt(8.61), -1);
  EXPECT_EQ(t.GrassAt(1.0), nullptr);
  const Terrain g = BuildTerrain(LoadScenario("grass"));
  ASSERT_EQ(g.grass.size(), 2u);
  EXPECT_EQ(g.GrassAt(1.0), nullptr);
  ASSERT_NE(g.GrassAt(3.0), nullptr);
  EXPECT_DOUBLE_EQ(g.GrassAt(3.0)->height, 0.25);
  EXPECT_TRUE(g.segments[1].has_grass);
  EXPECT_NEAR(g.segments[1].max_height, 0.05, kRoughHeightTol);
  EXPECT_NEAR(g.segments[2].max_height, 0.01, kRoughHeightTol);
}

TEST(Terrain, RejectsBadSpacing) {
  EXPECT_THROW(BuildTerrain(LoadScenario("testbed"), 0.0), std::invalid_argument);
}

// The MuJoCo hfield filled from the terrain must put the surface where HeightAt says.
TEST(Hfield, MujocoRaysHitTerrainHeights) {
  const Terrain& t = Testbed();
  const std::string xml = "<mujoco><asset>" + HeightfieldAssetMjcf(t) + "</asset><worldbody>" +
                          HeightfieldGeomMjcf(t) + "</worldbody></mujoco>";
  std::string err;
  mjModel* m = LoadMjcfString(xml, &err);
  ASSERT_NE(m, nullptr) << err;
  FillHeightfield(t, m, mj_name2id(m, mjOBJ_HFIELD, kTerrainHfieldName));
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  // MuJoCo triangulates each cell while HeightAt is bilinear; at grid samples both agree up to
  // float storage of the normalised data (elevation * 2^-24 ~ 1e-8 m) and ray rounding.
  constexpr double kRayTol = 1e-5;
  std::mt19937 rng(3);
  const Heightfield& h = t.hfield;
  for (int k = 0; k < 200; ++k) {
    const int r = static_cast<int>(rng() % static_cast<unsigned>(h.rows - 2)) + 1;
    const int c = static_cast<int>(rng() % static_cast<unsigned>(h.cols - 2)) + 1;
    const mjtNum x = h.x_min + c * h.spacing;
    const mjtNum y = h.y_min + r * h.spacing;
    const mjtNum start[3] = {x, y, 2.0};
    const mjtNum dir[3] = {0.0, 0.0, -1.0};
    int geom = -1;
    const mjtNum dist = mj_ray(m, d, start, dir, nullptr, 1, -1, &geom);
    ASSERT_GE(dist, 0.0);
    EXPECT_NEAR(2.0 - dist, h.heights[r * h.cols + c], kRayTol) << "x " << x << " y " << y;
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}

// Tiles of the visual terrain: on the grid, a whole texture period apart, covering it all.
TEST(Hfield, TilesLieOnTheGridAWholeTexturePhaseApart) {
  for (double spacing : {0.01, 0.02, 0.005}) {
    for (double length : {4.0, 7.33, 8.6}) {
      Heightfield h;
      h.spacing = spacing;
      h.x_min = -1.5;
      h.cols = static_cast<int>(std::ceil((length + 3.0) / spacing)) + 1;
      h.rows = 3;
      h.heights.assign(static_cast<std::size_t>(h.rows * h.cols), 0.0);
      const std::vector<TerrainTile> tiles = TerrainTiles(h);
      ASSERT_GE(tiles.size(), 3u) << spacing << " " << length;
      const HfieldPlacement whole = PlaceHeightfield(h);
      // Every spacing here divides a quarter period: tiles a quarter period long.
      const double tile_length = kTexturePeriodX / kTexturePhases;
      const int step = static_cast<int>(std::lround(tile_length / spacing));
      // Covering the grid, running at most a tile past its ends.
      const int last = tiles.back().col_begin + tiles.back().cols - 1;
      EXPECT_LE(tiles.front().col_begin, 0);
      EXPECT_GT(tiles.front().col_begin, -step);
      EXPECT_GE(last, h.cols - 1);
      EXPECT_LT(last, h.cols - 1 + step);
      for (std::size_t k = 0; k < tiles.size(); ++k) {
        const TerrainTile& tile = tiles[k];
        // Its first sample is grid column col_begin, its last col_begin + cols - 1.
        const double x_first = tile.placement.p_WG.x() - tile.placement.radius_x;
        EXPECT_NEAR(x_first, h.x_min + tile.col_begin * spacing, 1e-9);
        EXPECT_NEAR(2.0 * tile.placement.radius_x, (tile.cols - 1) * spacing, 1e-9);
        // A whole number of tile lengths from the centre, wearing the texture phase of that
        // offset: phase p for p quarter periods (mod a period) further along x.
        const double lengths = (tile.placement.p_WG.x() - whole.p_WG.x()) / tile_length;
        EXPECT_NEAR(lengths, std::round(lengths), 1e-9);
        const int j = static_cast<int>(std::lround(lengths));
        EXPECT_EQ(tile.phase, ((j % kTexturePhases) + kTexturePhases) % kTexturePhases);
        EXPECT_EQ(tile.placement.p_WG.y(), whole.p_WG.y());
        EXPECT_EQ(tile.placement.radius_y, whole.radius_y);
        if (k > 0) {
          const int prev_end = tiles[k - 1].col_begin + tiles[k - 1].cols - 1;
          EXPECT_GE(prev_end, tile.col_begin);      // no gap
          EXPECT_LE(prev_end, tile.col_begin + 1);  // at most one interval of overlap
        }
        EXPECT_LE(std::abs(tile.cols - 1 - step), 1);  // a tile length long
      }
    }
  }
  // A period that is not a whole number of intervals: one tile, the whole grid.
  Heightfield h;
  h.spacing = 0.03;
  h.cols = 400;
  h.rows = 2;
  h.heights.assign(800, 0.0);
  const std::vector<TerrainTile> one = TerrainTiles(h);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].col_begin, 0);
  EXPECT_EQ(one[0].cols, h.cols);
}

// The tiles filled from the terrain put the surface where the single hfield does.
TEST(Hfield, MujocoRaysHitTheSameHeightsOnTheTiles) {
  const Terrain& t = Testbed();
  const std::string xml = "<mujoco><asset>" + TerrainTilesAssetMjcf(t) + "</asset><worldbody>" +
                          TerrainTilesGeomMjcf(t) + "</worldbody></mujoco>";
  std::string err;
  mjModel* m = LoadMjcfString(xml, &err);
  ASSERT_NE(m, nullptr) << err;
  EXPECT_EQ(m->nhfield, static_cast<int>(TerrainTiles(t.hfield).size()));
  std::string error;
  ASSERT_TRUE(FillVisualTerrain(t, m, &error)) << error;
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  constexpr double kRayTol = 1e-5;  // as MujocoRaysHitTerrainHeights
  std::mt19937 rng(5);
  const Heightfield& h = t.hfield;
  for (int k = 0; k < 300; ++k) {
    const int r = static_cast<int>(rng() % static_cast<unsigned>(h.rows - 2)) + 1;
    const int c = static_cast<int>(rng() % static_cast<unsigned>(h.cols - 2)) + 1;
    const mjtNum start[3] = {h.x_min + c * h.spacing, h.y_min + r * h.spacing, 2.0};
    const mjtNum dir[3] = {0.0, 0.0, -1.0};
    int geom = -1;
    // Rays are cast on the tiles only; flg_static so that world geoms count.
    const mjtNum dist = mj_ray(m, d, start, dir, nullptr, 1, -1, &geom);
    ASSERT_GE(dist, 0.0);
    EXPECT_NEAR(2.0 - dist, h.heights[r * h.cols + c], kRayTol) << "column " << c;
  }
  // A model whose tile does not fit the terrain is refused with its name.
  Heightfield other = h;
  other.rows += 1;
  other.heights.resize(static_cast<std::size_t>(other.rows * other.cols), 0.0);
  Terrain wrong = t;
  wrong.hfield = other;
  EXPECT_FALSE(FillVisualTerrain(wrong, m, &error));
  EXPECT_NE(error.find("terrain_tile_0"), std::string::npos) << error;
  mj_deleteData(d);
  mj_deleteModel(m);
}

// Each tile's texture phase p wears the ground texture rolled by p quarters of its width, texel
// for texel; a copy that is not the ground texture's size is refused with its name.
TEST(Hfield, TheRolledTexturesAreTheGroundTextureShiftedByTheirPhase) {
  const Terrain& t = Testbed();
  const std::string assets = TerrainTilesAssetMjcf(t);
  const std::string geoms = TerrainTilesGeomMjcf(t);
  std::string err;
  mjModel* m = LoadMjcfString(
      "<mujoco><asset>" + assets + "</asset><worldbody>" + geoms + "</worldbody></mujoco>", &err);
  ASSERT_NE(m, nullptr) << err;
  std::string error;
  ASSERT_TRUE(FillVisualTerrain(t, m, &error)) << error;
  const int base = mj_name2id(m, mjOBJ_TEXTURE, kTerrainTextureName);
  ASSERT_GE(base, 0);
  const int w = m->tex_width[base];
  const int h = m->tex_height[base];
  ASSERT_EQ(w, kTerrainTextureSize);
  const mjtByte* src = m->tex_rgb + m->tex_adr[base];
  for (int p = 1; p < kTexturePhases; ++p) {
    const std::string name = std::string(kTerrainTextureName) + "_p" + std::to_string(p);
    const int id = mj_name2id(m, mjOBJ_TEXTURE, name.c_str());
    ASSERT_GE(id, 0) << name;
    const mjtByte* dst = m->tex_rgb + m->tex_adr[id];
    int mismatches = 0;
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        const int from = (c + p * w / kTexturePhases) % w;
        for (int k = 0; k < 3; ++k) {
          mismatches += dst[3 * (r * w + c) + k] != src[3 * (r * w + from) + k];
        }
      }
    }
    EXPECT_EQ(mismatches, 0) << name;
    // Not the texture itself: the random dots do not repeat after a quarter of the width.
    EXPECT_NE(std::memcmp(dst, src, static_cast<std::size_t>(3 * w * h)), 0) << name;
  }
  // Every tile wears its phase's material.
  const std::vector<TerrainTile> tiles = TerrainTiles(t.hfield);
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const int g = mj_name2id(m, mjOBJ_GEOM, (kTerrainTilePrefix + std::to_string(k)).c_str());
    ASSERT_GE(g, 0);
    const std::string material = mj_id2name(m, mjOBJ_MATERIAL, m->geom_matid[g]);
    const std::string want = tiles[k].phase == 0 ? std::string(kTerrainMaterialName)
                                                 : std::string(kTerrainMaterialName) + "_p" +
                                                       std::to_string(tiles[k].phase);
    EXPECT_EQ(material, want) << "tile " << k;
  }
  mj_deleteModel(m);

  // A rolled copy of another size is refused, naming it.
  std::string small = assets;
  const std::string full =
      "name=\"terrain_tex_p1\" type=\"2d\" builtin=\"flat\" width=\"512\" height=\"512\"";
  const std::size_t at = small.find(full);
  ASSERT_NE(at, std::string::npos) << small.substr(0, 600);
  small.replace(
      at, full.size(),
      "name=\"terrain_tex_p1\" type=\"2d\" builtin=\"flat\" width=\"256\" height=\"256\"");
  m = LoadMjcfString(
      "<mujoco><asset>" + small + "</asset><worldbody>" + geoms + "</worldbody></mujoco>", &err);
  ASSERT_NE(m, nullptr) << err;
  EXPECT_FALSE(FillVisualTerrain(t, m, &error));
  EXPECT_NE(error.find("terrain_tex_p1"), std::string::npos) << error;
  mj_deleteModel(m);
}

}  // namespace
}  // namespace weaver::sim
