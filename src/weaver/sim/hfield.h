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
#include <vector>

#include "weaver/sim/mujoco_fwd.h"
#include "weaver/sim/terrain.h"

namespace weaver::sim {

/// Name of the terrain hfield asset and geom in every MJCF of the simulator.
inline constexpr const char* kTerrainHfieldName = "terrain";
/// Name of the ground material (random-dot texture that gives stereo matching something to see).
inline constexpr const char* kTerrainMaterialName = "terrain_mat";
/// Name of the ground texture of kTerrainMaterialName (the rolled copies append "_p<phase>").
inline constexpr const char* kTerrainTextureName = "terrain_tex";
/// Side of the square ground texture [texels].
inline constexpr int kTerrainTextureSize = 512;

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

/// MJCF `<asset>` children: the random-dot ground texture and the material "terrain_mat" (texture
/// period kTexturePeriodX along x on a heightfield, below).
std::string TerrainMaterialMjcf();

/// MJCF `<asset>` children: the hfield "terrain" (nrow, ncol, size) and TerrainMaterialMjcf().
std::string HeightfieldAssetMjcf(const Terrain& terrain);

/// MJCF `<worldbody>` child: the geom "terrain" of type hfield at its placement, with material
/// "terrain_mat"; `attributes` is appended verbatim (e.g. contype, conaffinity, friction).
std::string HeightfieldGeomMjcf(const Terrain& terrain, const std::string& attributes = "");

/// Copies the terrain heights into hfield `hfield_id` of a loaded model, normalised to [0, 1]
/// by the placement above. Aborts (WEAVER_CHECK) if the model's hfield has another shape.
void FillHeightfield(const Terrain& terrain, mjModel* m, int hfield_id);

// ---- Visual terrain in tiles -------------------------------------------------------------------
// MuJoCo draws a heightfield whole, and the course's (a 1 cm grid, ~10^5 triangles per course
// metre) is nearly all the cost of a camera frame although a camera sees a metre or two of it.
// The visual model of the cameras therefore carries the same surface cut into tiles along x, so
// that frustum culling leaves out the tiles out of view; the physics keeps the single hfield.
// The tiles reproduce the image: every tile sample is a grid sample (same triangles), and MuJoCo
// maps the 2-D texture in the geom's own frame (s = texrepeat * x / 2 - 1/2 for a heightfield
// with texuniform), so a tile centred a distance d from the single hfield's centre samples the
// texture shifted by d / kTexturePeriodX of its width. Tiles are a quarter period long
// (kTexturePhases; one interval more, overlapping by it, where the grid has an odd number of
// intervals) and centred a whole number of tile lengths from the centre; a tile whose centre is
// p quarter periods off (p = 1, 2, 3) wears a copy of the texture rolled by p quarters of its
// width ("terrain_tex_p<p>", filled by FillVisualTerrain), so the dots continue across the seams.
// The two end tiles run up to a tile past the grid's ends with the edge heights continued, as the
// grid's own margin is. Only there do the images differ: ground instead of the background.

/// texrepeat of the terrain materials (the ground's and its rolled copies') [-].
inline constexpr double kTerrainTexRepeat = 1.0;
/// Texture period along x of the terrain material [m]: 2 / texrepeat (see above).
inline constexpr double kTexturePeriodX = 2.0 / kTerrainTexRepeat;
/// Prefix of the tiles' hfield assets and geoms ("terrain_tile_<k>").
inline constexpr const char* kTerrainTilePrefix = "terrain_tile_";
/// Texture phases of the tiles: a tile is kTexturePeriodX / kTexturePhases long where the grid
/// spacing divides that (else a whole period, one phase). Chosen: 4 (0.5 m tiles), where the
/// cameras' view (about 2 m ahead, hfield.h above) leaves out most of the tiles; the texture
/// width (512 texels) divides by it, so each rolled copy is texel-exact.
inline constexpr int kTexturePhases = 4;

/// One tile of the visual terrain: columns [col_begin, col_begin + cols) of the terrain's grid;
/// col_begin may be negative and the end past the grid (edge heights continued).
struct TerrainTile {
  int col_begin = 0;
  int cols = 0;               ///< samples along x
  int phase = 0;              ///< texture phase in [0, kTexturePhases) (0: terrain_mat itself)
  HfieldPlacement placement;  ///< radius_x from cols; y, z, elevation and base as the single one
};

/// The tiles covering `hfield`, in order of x (see above). A single tile, the whole grid, when the
/// period is not a whole number of grid intervals or the grid is shorter than about three tiles.
std::vector<TerrainTile> TerrainTiles(const Heightfield& hfield);

/// MJCF `<asset>` children for the tiled visual terrain: TerrainMaterialMjcf(), the rolled
/// textures and their materials (phases 1..kTexturePhases-1) and one hfield per tile.
std::string TerrainTilesAssetMjcf(const Terrain& terrain);
/// MJCF `<worldbody>` children: one non-colliding hfield geom per tile, with its phase's material.
std::string TerrainTilesGeomMjcf(const Terrain& terrain);

/// Fills the terrain of a loaded visual model before mjr_makeContext: the single hfield
/// "terrain" and/or the tiles and their rolled textures, whichever the model has. False with
/// *error if one of them does not have the shape `terrain` gives it.
bool FillVisualTerrain(const Terrain& terrain, mjModel* m, std::string* error);

}  // namespace weaver::sim
