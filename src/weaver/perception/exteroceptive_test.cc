#include "weaver/perception/exteroceptive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "weaver/common/config.h"

namespace weaver::perception {
namespace {

// Rounding only.
constexpr double kExact = 1e-9;
// Ground height in G: the body origin is 0.22 m above the ground.
constexpr double kGroundZ = -0.22;
// DEM cells average tens of points, each with a few millimetres of SGBM error.
constexpr double kCellTolerance = 0.01;
constexpr double kMeanTolerance = 0.003;

const Pose3 kX_BC = CameraPoseInBody(Vec3(0.19, 0.05, 0.06), 0.70);
const StereoIntrinsics kIntrinsics = IntrinsicsFromFovy(320, 240, 1.0472, 0.1);

struct Pair {
  std::vector<std::uint8_t> left, right;
  StereoImages images() const { return {left.data(), right.data(), 1, false}; }
};

// Exact pair of the textured ground z_W = 0 seen by the body at `rpy` and 0.22 m height.
Pair GroundPair(const RollPitchYaw& rpy, const Vec3& p_WB) {
  Pose3 X_WB = Pose3::Identity();
  X_WB.linear() = FromRollPitchYaw(rpy);
  X_WB.translation() = p_WB;
  Pair pair;
  RenderPlaneStereoPair(kIntrinsics, X_WB * kX_BC, 11, 0.005, &pair.left, &pair.right);
  return pair;
}

TEST(Exteroceptive, ConfigRoundTripsAndIsStrict) {
  const ExteroceptiveConfig defaults;
  const std::string yaml = ConfigToYaml(defaults);
  const auto loaded = LoadConfigText<ExteroceptiveConfig>(yaml, "test");
  EXPECT_EQ(loaded.a_e1, 0.75);
  EXPECT_EQ(loaded.feature_scale, defaults.feature_scale);
  EXPECT_EQ(loaded.dem.cell_size, defaults.dem.cell_size);
  EXPECT_EQ(loaded.stereo.num_disparities, 96);
  EXPECT_THROW(LoadConfigText<ExteroceptiveConfig>(yaml + "bogus: 1\n", "test"), ConfigError);
  try {
    std::string bad = yaml;
    const std::size_t at = bad.find("num_disparities: 96");
    ASSERT_NE(at, std::string::npos) << yaml;
    bad.replace(at, 19, "num_disparities: 90");
    LoadConfigText<ExteroceptiveConfig>(bad, "test");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    std::string all;
    for (const auto& p : e.problems()) all += p + "\n";
    EXPECT_NE(all.find("num_disparities"), std::string::npos) << all;
  }
}

class ExteroceptiveFlat : public ::testing::TestWithParam<RollPitchYaw> {};

TEST_P(ExteroceptiveFlat, FlatGroundGivesAFlatDemAndLowParameters) {
  const RollPitchYaw rpy = GetParam();
  const Vec3 p_WB(1.0, -0.5, 0.22);
  const Pair pair = GroundPair(rpy, p_WB);
  ExteroceptivePerception perception{ExteroceptiveConfig{}};
  const ExteroceptiveResult r =
      perception.Process(pair.images(), kIntrinsics, kX_BC, rpy, p_WB, 2.5);
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.stamp, 2.5);
  EXPECT_GT(r.valid_fraction, 0.9);
  EXPECT_LT(r.r_e, 0.08);
  EXPECT_LT(r.h_e, 0.05);
  const Dem& dem = perception.dem();
  double sum = 0.0;
  int n = 0;
  for (int iy = 0; iy < dem.ny(); ++iy) {
    for (int ix = 0; ix < dem.nx(); ++ix) {
      if (!dem.usable(ix, iy)) continue;
      EXPECT_NEAR(dem.height(ix, iy), kGroundZ, kCellTolerance) << ix << " " << iy;
      sum += dem.height(ix, iy);
      ++n;
    }
  }
  EXPECT_NEAR(sum / n, kGroundZ, kMeanTolerance);
  // The plane's inclination stays below a degree.
  EXPECT_LT(r.features[1], 0.017);
  // Patch centre: 0.6 m ahead of the body along its heading.
  EXPECT_NEAR(r.patch.centre_W.x(), p_WB.x() + 0.6 * std::cos(rpy.yaw), kExact);
  EXPECT_NEAR(r.patch.centre_W.y(), p_WB.y() + 0.6 * std::sin(rpy.yaw), kExact);
  EXPECT_NEAR(r.patch.half_length, 0.25, kExact);
  EXPECT_NEAR(r.patch.half_width, 0.2, kExact);
}

INSTANTIATE_TEST_SUITE_P(Attitudes, ExteroceptiveFlat,
                         ::testing::Values(RollPitchYaw{0.0, 0.0, 0.0},
                                           RollPitchYaw{0.06, -0.1, 0.7},
                                           RollPitchYaw{-0.08, 0.08, -2.0}),
                         [](const auto& p) { return "attitude" + std::to_string(p.index); });

TEST(Exteroceptive, BlindCameraIsFlaggedAndBounded) {
  ExteroceptivePerception perception{ExteroceptiveConfig{}};
  for (const std::uint8_t value : {std::uint8_t{0}, std::uint8_t{128}}) {
    const std::vector<std::uint8_t> image(320 * 240, value);
    const ExteroceptiveResult r = perception.Process({image.data(), image.data(), 1, false},
                                                     kIntrinsics, kX_BC, {}, Vec3(0, 0, 0.22), 0.0);
    EXPECT_FALSE(r.valid);
    EXPECT_LT(r.valid_fraction, 0.05);
    EXPECT_TRUE(std::isfinite(r.r_e) && r.r_e >= 0.0 && r.r_e <= 1.0);
    EXPECT_TRUE(std::isfinite(r.h_e) && r.h_e >= 0.0 && r.h_e <= 1.0);
  }
  // Missing buffers and a non-finite attitude are flagged too.
  const ExteroceptiveResult none =
      perception.Process({}, kIntrinsics, kX_BC, {}, Vec3(0, 0, 0.22), 0.0);
  EXPECT_FALSE(none.valid);
  EXPECT_EQ(none.r_e, 0.0);
  const Pair pair = GroundPair({}, Vec3(0, 0, 0.22));
  const ExteroceptiveResult nan = perception.Process(
      pair.images(), kIntrinsics, kX_BC, {std::nan(""), 0.0, 0.0}, Vec3(0, 0, 0.22), 0.0);
  EXPECT_FALSE(nan.valid);
  EXPECT_TRUE(std::isfinite(nan.patch.centre_W.x()));
}

TEST(Exteroceptive, ResultsFeedTheTerrainMap) {
  const ExteroceptiveConfig config;
  ExteroceptivePerception perception(config);
  TerrainMap map(config.map);
  const Vec3 p_WB(0.0, 0.0, 0.22);
  const Pair pair = GroundPair({}, p_WB);
  const ExteroceptiveResult r = perception.Process(pair.images(), kIntrinsics, kX_BC, {}, p_WB, 0);
  ASSERT_TRUE(r.valid);
  EXPECT_GT(map.Update(r.patch, r.r_e, r.h_e), 0);
  // The patch lies ahead: unknown under the body, known once the body reaches it.
  EXPECT_FALSE(map.QueryMax(Vec2(0.0, 0.0), 0.3).known);
  const TerrainQuery q = map.QueryMax(Vec2(0.6, 0.0));
  EXPECT_TRUE(q.known);
  EXPECT_NEAR(q.r_e, r.r_e, 1e-6);
}

}  // namespace
}  // namespace weaver::perception
