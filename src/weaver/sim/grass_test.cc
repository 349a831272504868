#include "weaver/sim/grass.h"

#include <gtest/gtest.h>

#include <string>

#include "weaver/sim/scenario.h"

namespace weaver::sim {
namespace {

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(Grass, NoGrassNoBlades) {
  const Terrain t = BuildTerrain(LoadScenario("testbed"));
  EXPECT_EQ(GrassBladeCount(t), 0);
  EXPECT_TRUE(GrassMjcf(t).empty());
}

TEST(Grass, BladesAtDensityAreNonCollidingAndDeterministic) {
  Scenario s = LoadScenario("testbed");
  s.segments[0].grass = GrassSpec{0.2, 100.0, 1.0};  // 1.4 m x 0.91 m -> 127 blades
  const Terrain t = BuildTerrain(s);
  const std::string xml = GrassMjcf(t);
  EXPECT_EQ(GrassBladeCount(t), 127);
  EXPECT_EQ(Count(xml, "<geom "), 127);
  EXPECT_EQ(Count(xml, "contype=\"0\" conaffinity=\"0\""), 127);
  EXPECT_EQ(Count(xml, "group=\"3\""), 127);
  EXPECT_EQ(xml, GrassMjcf(t));
  s.seed += 1;
  EXPECT_NE(xml, GrassMjcf(BuildTerrain(s)));
}

TEST(Grass, CountIsCapped) {
  Scenario s = LoadScenario("grass");
  for (auto& seg : s.segments) {
    if (seg.grass) seg.grass->density = 5000.0;  // 6 m x 1.5 m -> 45000 blades asked for
  }
  const Terrain t = BuildTerrain(s);
  EXPECT_EQ(BuildTerrain(LoadScenario("grass")).grass.size(), 2u);
  EXPECT_LE(GrassBladeCount(t), kMaxGrassBlades);
  EXPECT_GE(GrassBladeCount(t), kMaxGrassBlades - 2);  // rounding per patch
}

}  // namespace
}  // namespace weaver::sim
