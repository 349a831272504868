#include "weaver/perception/terrain_map.h"

#include <gtest/gtest.h>

#include <cmath>

#include "weaver/common/types.h"

namespace weaver::perception {
namespace {

// Values are stored as float.
constexpr double kFloat = 1e-6;

PatchFootprint Patch(double x, double y, double yaw) { return {Vec2(x, y), yaw, 0.25, 0.2}; }

TEST(TerrainMap, UnknownUntilUpdated) {
  TerrainMap map{TerrainMapConfig{}};
  const TerrainQuery q = map.QueryMax(Vec2(1.0, 0.0));
  EXPECT_FALSE(q.known);
  EXPECT_EQ(q.cells, 0);
  EXPECT_EQ(q.r_e, 0.0);
}

TEST(TerrainMap, QueryReturnsTheMaximumInTheCircle) {
  TerrainMap map{TerrainMapConfig{}};
  EXPECT_GT(map.Update(Patch(1.0, 0.0, 0.0), 0.2, 0.7), 0);
  EXPECT_GT(map.Update(Patch(1.5, 0.0, 0.0), 0.6, 0.1), 0);
  // Both patches within 0.4 m of x = 1.25: the highest of each parameter.
  const TerrainQuery both = map.QueryMax(Vec2(1.25, 0.0), 0.4);
  EXPECT_TRUE(both.known);
  EXPECT_NEAR(both.r_e, 0.6, kFloat);
  EXPECT_NEAR(both.h_e, 0.7, kFloat);
  // Only the first patch within a small circle at its centre.
  const TerrainQuery first = map.QueryMax(Vec2(0.9, 0.0), 0.1);
  EXPECT_NEAR(first.r_e, 0.2, kFloat);
  EXPECT_NEAR(first.h_e, 0.7, kFloat);
  // Nothing known 1 m to the side.
  EXPECT_FALSE(map.QueryMax(Vec2(1.25, 1.0), 0.3).known);
}

TEST(TerrainMap, CircleExcludesTheCornersOfItsBoundingBox) {
  TerrainMapConfig config;
  config.cell_size = 0.1;
  TerrainMap map(config);
  // A small patch diagonally 0.35 m from the query point: inside its bounding box, outside a
  // 0.3 m circle.
  map.Update({Vec2(1.25, 0.25), 0.0, 0.05, 0.05}, 0.9, 0.9);
  EXPECT_FALSE(map.QueryMax(Vec2(1.0, 0.0), 0.3).known);
  EXPECT_TRUE(map.QueryMax(Vec2(1.0, 0.0), 0.4).known);
}

TEST(TerrainMap, RotatedFootprintCoversTheRotatedRectangle) {
  TerrainMap map{TerrainMapConfig{}};
  // Heading +y: the long side (0.5 m) runs along y_W, the short side (0.4 m) along x_W.
  map.Update(Patch(2.0, 0.0, 0.5 * kPi), 0.5, 0.5);
  EXPECT_TRUE(map.QueryMax(Vec2(2.0, 0.22), 0.04).known);
  EXPECT_FALSE(map.QueryMax(Vec2(2.22, 0.0), 0.04).known);
}

TEST(TerrainMap, NewObservationsBlend) {
  TerrainMapConfig config;
  config.blend = 0.5;
  TerrainMap map(config);
  map.Update(Patch(1.0, 0.0, 0.0), 0.2, 0.0);
  map.Update(Patch(1.0, 0.0, 0.0), 0.6, 1.0);
  const TerrainQuery q = map.QueryMax(Vec2(1.0, 0.0), 0.05);
  EXPECT_NEAR(q.r_e, 0.4, kFloat);
  EXPECT_NEAR(q.h_e, 0.5, kFloat);
}

TEST(TerrainMap, BadOrOutsideUpdatesWriteNothing) {
  TerrainMap map{TerrainMapConfig{}};
  EXPECT_EQ(map.Update(Patch(500.0, 0.0, 0.0), 0.5, 0.5), 0);
  EXPECT_EQ(map.Update(Patch(1e300, -1e300, 0.0), 0.5, 0.5), 0);
  EXPECT_EQ(map.Update(Patch(1.0, 0.0, 0.0), std::nan(""), 0.5), 0);
  EXPECT_FALSE(map.QueryMax(Vec2(1.0, 0.0), 1.0).known);
  EXPECT_FALSE(map.QueryMax(Vec2(1e300, 0.0), 1.0).known);
  // Values are clamped to [0, 1].
  map.Update(Patch(1.0, 0.0, 0.0), 3.0, -1.0);
  const TerrainQuery q = map.QueryMax(Vec2(1.0, 0.0), 0.1);
  EXPECT_NEAR(q.r_e, 1.0, kFloat);
  EXPECT_NEAR(q.h_e, 0.0, kFloat);
  map.Clear();
  EXPECT_FALSE(map.QueryMax(Vec2(1.0, 0.0), 1.0).known);
}

}  // namespace
}  // namespace weaver::perception
