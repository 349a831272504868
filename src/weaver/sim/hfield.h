#pragma once
/// The terrain heightfield as a MuJoCo hfield asset, shared by the physics world and the visual
/// model of the cameras. MuJoCo 2.2.2 rejects the `elevation` XML attribute, so the asset is
/// declared with its size only and FillHeightfield writes the samples after mj_loadXML (and
/// before mjr_makeContext when rendering, which uploads the mesh to the GPU).
///
/// MuJoCo hfield conventions: size = (radius_x, radius_y, elevation_z, base_z); nrow samples
/// along y, ncol along x; sample (r, c) lies at (-radius_x + 2 radius_x c / (ncol - 1),
/// -radius_y + 2 radius_y r / (nrow - 1)) in the geom frame; data in [0, 1] scaled by
/// elevation_z above the geom origin.

#include <string>

#include "weaver/sim/terrain.h"

struct mjModel_;
typedef struct mjModel_ mjModel;  // NOLINT(modernize-use-using): matches MuJoCo's own typedef

namespace weaver::sim {

/// Name of the terrain hfield asset and geom in every MJCF of the simulator.
inline constexpr const char* kTerrainHfieldName = "terrain";
/// Name of the ground material (random-dot texture that gives stereo matching something to see).
inline constexpr const char* kTerrainMaterialName = "terrain_mat";

/// Where the hfield geom sits in W and how big it is (MuJoCo size attribute).
struct HfieldPlacement {
  double radius_x = 0.0;     ///< half length along x [m]
  double radius_y = 0.0;     ///< half width along y [m]
  double elevation_z = 0.0;  ///< height of data value 1 above the geom origin [m]
  double base_z = 0.0;       ///< thickness below the geom origin [m]
  Vec3 p_WG = Vec3::Zero();  ///< geom origin in W [m] (z = lowest terrain height)
};

/// Placement of the heightfield of `hfield` (elevation at least 1 mm, base 0.1 m).
HfieldPlacement PlaceHeightfield(const Heightfield& hfield);

/// MJCF `<asset>` children: the hfield "terrain" (nrow, ncol, size), its random-dot texture and
/// the material "terrain_mat".
std::string HeightfieldAssetMjcf(const Terrain& terrain);

/// MJCF `<worldbody>` child: the geom "terrain" of type hfield at its placement, with material
/// "terrain_mat"; `attributes` is appended verbatim (e.g. contype, conaffinity, friction).
std::string HeightfieldGeomMjcf(const Terrain& terrain, const std::string& attributes = "");

/// Copies the terrain heights into hfield `hfield_id` of a loaded model, normalised to [0, 1]
/// by the placement above. Aborts (WEAVER_CHECK) if the model's hfield has another shape.
void FillHeightfield(const Terrain& terrain, mjModel* m, int hfield_id);

}  // namespace weaver::sim
