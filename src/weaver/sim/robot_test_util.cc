#include "weaver/sim/robot_test_util.h"

namespace weaver::sim::testing {

Terrain MakeFlatTerrain(double z) {
  Terrain t;
  t.name = "flat_test";
  t.width = 2.0;
  Heightfield& hf = t.hfield;
  hf.spacing = 0.05;
  hf.x_min = -1.0;
  hf.y_min = -1.0;
  hf.cols = 81;
  hf.rows = 41;
  hf.heights.assign(static_cast<std::size_t>(hf.rows * hf.cols), z);
  return t;
}

Terrain MakeGrassTerrain(double height, double drag) {
  Terrain t = MakeFlatTerrain();
  t.name = "grass_test";
  t.grass.push_back(GrassPatch{-1.0, 3.0, height, 200.0, drag});
  return t;
}

}  // namespace weaver::sim::testing
