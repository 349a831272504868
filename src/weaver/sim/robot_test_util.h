#pragma once
/// Helpers shared by the robot-half sim tests: small hand-built terrains.

#include "weaver/sim/terrain.h"

namespace weaver::sim::testing {

/// Flat ground at height z [m] covering x in [-1, 3] m, y in [-1, 1] m on a 5 cm grid.
Terrain MakeFlatTerrain(double z = 0.0);

/// Flat terrain whose whole length lies under one grass patch of the given height [m] and
/// drag [N s/m].
Terrain MakeGrassTerrain(double height, double drag);

}  // namespace weaver::sim::testing
