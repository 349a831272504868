#include "weaver/perception/terrain_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace weaver::perception {
namespace {

// Exact arithmetic on a synthetic grid: only rounding remains.
constexpr double kExact = 1e-9;

Dem MakeDem(const std::function<double(double, double)>& z) {
  Dem dem{DemConfig{}};
  for (int iy = 0; iy < dem.ny(); ++iy) {
    for (int ix = 0; ix < dem.nx(); ++ix) dem.SetHeight(ix, iy, z(dem.x(ix), dem.y(iy)));
  }
  return dem;
}

TerrainFeatures Features(const Dem& dem) {
  TerrainFeatureExtractor extractor(TerrainFeatureConfig{}, DemConfig{});
  return extractor.Compute(dem);
}

// Relief like the simulator's "rough" segments: random heights in [0, max_height] on a lattice
// of `feature` [m], bilinearly interpolated, plus stereo-like noise.
std::function<double(double, double)> Rough(double max_height, double feature, unsigned seed) {
  auto lattice = std::make_shared<std::vector<double>>(64 * 64);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, max_height);
  for (double& h : *lattice) h = u(rng);
  return [lattice, feature](double x, double y) {
    const double gx = x / feature + 8.0;
    const double gy = y / feature + 8.0;
    const int ix = static_cast<int>(gx);
    const int iy = static_cast<int>(gy);
    const double tx = gx - ix;
    const double ty = gy - iy;
    auto at = [&](int i, int j) { return (*lattice)[static_cast<std::size_t>(j * 64 + i)]; };
    return -0.22 + (at(ix, iy) * (1 - tx) + at(ix + 1, iy) * tx) * (1 - ty) +
           (at(ix, iy + 1) * (1 - tx) + at(ix + 1, iy + 1) * tx) * ty;
  };
}

std::function<double(double, double)> Blocks(double max_height, double size, unsigned seed) {
  auto lattice = std::make_shared<std::vector<double>>(64 * 64);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, max_height);
  for (double& h : *lattice) h = u(rng);
  return [lattice, size](double x, double y) {
    const int ix = static_cast<int>(std::floor(x / size)) + 8;
    const int iy = static_cast<int>(std::floor(y / size)) + 8;
    return -0.22 + (*lattice)[static_cast<std::size_t>(iy * 64 + ix)];
  };
}

std::function<double(double, double)> WithNoise(std::function<double(double, double)> z,
                                                double sigma, unsigned seed) {
  auto rng = std::make_shared<std::mt19937>(seed);
  return [z, sigma, rng](double x, double y) {
    std::normal_distribution<double> n(0.0, sigma);
    return z(x, y) + n(*rng);
  };
}

TEST(TerrainFeatures, HorizontalPlaneHasZeroFeatures) {
  const TerrainFeatures f = Features(MakeDem([](double, double) { return -0.25; }));
  ASSERT_TRUE(f.ok);
  for (int i = 0; i < kNumTerrainFeatures; ++i) EXPECT_NEAR(f.f[i], 0.0, kExact) << "f_e" << i + 1;
  EXPECT_NEAR(f.plane_coefficients(0), -0.25, kExact);
  const TerrainParameterWeights w;
  EXPECT_NEAR(RoughnessParameter(f, w), 0.0, kExact);
  EXPECT_NEAR(StepHeightParameter(f, w), 0.0, kExact);
}

TEST(TerrainFeatures, TiltedPlaneGivesItsInclinationInFe2Only) {
  for (const double angle : {0.05, 0.2, 0.5}) {
    for (const double azimuth : {0.0, 0.7, 2.0}) {
      const double g = std::tan(angle);
      const TerrainFeatures f = Features(MakeDem([&](double x, double y) {
        return -0.2 + g * (std::cos(azimuth) * x + std::sin(azimuth) * y);
      }));
      ASSERT_TRUE(f.ok);
      EXPECT_NEAR(f.f[1], angle, kExact);
      for (const int i : {0, 2, 3, 4, 5, 6}) EXPECT_NEAR(f.f[i], 0.0, 1e-7) << "f_e" << i + 1;
    }
  }
}

TEST(TerrainFeatures, StepGivesItsHeightAndBorderedPlanarArea) {
  double previous_h_e = 0.0;
  for (const double h : {0.05, 0.1, 0.2}) {
    const TerrainFeatures f =
        Features(MakeDem([h](double x, double) { return x < 0.6 ? -0.22 : -0.22 + h; }));
    ASSERT_TRUE(f.ok);
    // The residual range of a step under a fitted plane is the step height (up to the plane's
    // drop across one cell on each side).
    EXPECT_NEAR(f.f[5], h, 0.1 * h);
    EXPECT_GT(f.f[3] * f.f[6], 0.0);
    // One straight edge across the 20-cell width of a 25 x 20 patch: 20 / sqrt(500).
    EXPECT_NEAR(f.f[6], 20.0 / std::sqrt(500.0), kExact);
    // Both sides are planar except the two cells next to the edge and the patch border.
    EXPECT_GT(f.f[3], 0.5 * 0.5 * 0.4);
    const double h_e = StepHeightParameter(f, TerrainParameterWeights{});
    EXPECT_GT(h_e, previous_h_e);
    previous_h_e = h_e;
  }
}

TEST(TerrainFeatures, TooFewCellsGiveFlaggedZeroFeatures) {
  Dem dem{DemConfig{}};
  dem.Clear();
  dem.SetHeight(3, 3, -0.2);
  dem.SetHeight(4, 3, 0.5);
  const TerrainFeatures f = Features(dem);
  EXPECT_FALSE(f.ok);
  for (const double v : f.f) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(RoughnessParameter(f, TerrainParameterWeights{}), 0.0);
  EXPECT_EQ(StepHeightParameter(f, TerrainParameterWeights{}), 0.0);
}

TEST(TerrainFeatures, ParametersAreBoundedOnWildTerrain) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  const TerrainFeatures f = Features(MakeDem([&](double, double) { return u(rng); }));
  ASSERT_TRUE(f.ok);
  for (const double v : f.f) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, 0.0);
  }
  const TerrainParameterWeights w;
  EXPECT_EQ(RoughnessParameter(f, w), 1.0);
  EXPECT_EQ(StepHeightParameter(f, w), 1.0);
  TerrainFeatures bad = f;
  bad.f[0] = std::nan("");
  EXPECT_EQ(RoughnessParameter(bad, w), 0.0);
}

TEST(TerrainFeatures, GapsDoNotBreakTheFeatures) {
  // A checkerboard of holes: every cell keeps usable neighbours in some direction.
  Dem dem{DemConfig{}};
  for (int iy = 0; iy < dem.ny(); ++iy) {
    for (int ix = 0; ix < dem.nx(); ++ix) {
      if ((ix / 3 + iy / 3) % 2 == 0) dem.SetHeight(ix, iy, -0.2 + 0.1 * dem.x(ix));
    }
  }
  const TerrainFeatures f = Features(dem);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.f[1], std::atan(0.1), kExact);
  EXPECT_NEAR(f.f[0], 0.0, kExact);
  EXPECT_NEAR(f.f[2], 0.0, kExact);
}

// The testbed segments (scenarios/testbed.yaml) on their own synthetic relief with 1.5 mm of
// height noise, with the default weights and scales: r_e must order flat < E < D < F with flat
// near zero, and blocks must give the highest h_e.
TEST(TerrainFeatures, TestbedTerrainsAreOrdered) {
  constexpr double kNoise = 0.0015;  // DEM cell noise seen on rendered stereo
  auto r_e_of = [](const std::function<double(double, double)>& z) {
    return RoughnessParameter(Features(MakeDem(z)), TerrainParameterWeights{});
  };
  auto h_e_of = [](const std::function<double(double, double)>& z) {
    return StepHeightParameter(Features(MakeDem(z)), TerrainParameterWeights{});
  };
  double flat = 0, e = 0, d = 0, fr = 0, h_blocks = 0, h_f = 0;
  constexpr int kSeeds = 5;
  for (unsigned s = 1; s <= kSeeds; ++s) {
    flat += r_e_of(WithNoise([](double, double) { return -0.22; }, kNoise, s)) / kSeeds;
    e += r_e_of(WithNoise(Rough(0.022, 0.05, s), kNoise, s)) / kSeeds;
    d += r_e_of(WithNoise(Rough(0.056, 0.08, s), kNoise, s)) / kSeeds;
    fr += r_e_of(WithNoise(Rough(0.144, 0.15, s), kNoise, s)) / kSeeds;
    h_f += h_e_of(WithNoise(Rough(0.144, 0.15, s), kNoise, s)) / kSeeds;
    h_blocks += h_e_of(WithNoise(Blocks(0.226, 0.2, s), kNoise, s)) / kSeeds;
  }
  RecordProperty("r_e_flat", std::to_string(flat));
  RecordProperty("r_e_E", std::to_string(e));
  RecordProperty("r_e_D", std::to_string(d));
  RecordProperty("r_e_F", std::to_string(fr));
  RecordProperty("h_e_F", std::to_string(h_f));
  RecordProperty("h_e_C", std::to_string(h_blocks));
  EXPECT_LT(flat, 0.08);
  EXPECT_GT(fr, 0.3);
  EXPECT_LT(flat, e);
  EXPECT_LT(e, d);
  EXPECT_LT(d, fr);
  EXPECT_GT(h_blocks, h_f);
  EXPECT_GT(h_blocks, 0.4);
}

}  // namespace
}  // namespace weaver::perception
