// The visual terrain in tiles (hfield.h): the same surface as the physics hfield, cut along x so
// that the cameras' frustum culling can leave out what they cannot see.

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "weaver/sim/hfield.h"

namespace weaver::sim {
namespace {

/// Name of tile k's hfield asset and geom.
std::string TileName(std::size_t k) { return kTerrainTilePrefix + std::to_string(k); }

/// Texture and material of texture phase p (phase 0: the ground material itself).
std::string PhaseTextureName(int p) {
  return p == 0 ? kTerrainTextureName : kTerrainTextureName + ("_p" + std::to_string(p));
}
std::string PhaseMaterialName(int p) {
  return p == 0 ? kTerrainMaterialName : kTerrainMaterialName + ("_p" + std::to_string(p));
}

/// The whole grid as one tile.
TerrainTile WholeGrid(const Heightfield& hf) {
  TerrainTile t;
  t.col_begin = 0;
  t.cols = hf.cols;
  t.placement = PlaceHeightfield(hf);
  return t;
}

/// Phases the grid allows: kTexturePhases when a period's samples divide by it, else 2 or 1.
int PhasesOf(int period) {
  for (int phases = kTexturePhases; phases > 1; phases /= 2) {
    if (period % phases == 0 && period / phases >= 2) return phases;
  }
  return 1;
}

}  // namespace

std::vector<TerrainTile> TerrainTiles(const Heightfield& hf) {
  const HfieldPlacement whole = PlaceHeightfield(hf);
  const double period_samples = kTexturePeriodX / hf.spacing;
  const int period = static_cast<int>(std::lround(period_samples));
  if (period < 2 || std::abs(period_samples - period) > 1e-6) return {WholeGrid(hf)};
  const int phases = PhasesOf(period);
  const int length = period / phases;  // samples between two tile centres
  // Columns are counted twice over so that the grid's centre, which falls between two samples
  // when the grid has an odd number of intervals, is a whole number: centre2 = cols - 1. A tile
  // centred there, or a whole number of tile lengths away, has its ends on samples when its
  // number of intervals has the parity of centre2 (the length is even or centre2 is).
  const int centre2 = hf.cols - 1;
  const int intervals = length + std::abs(centre2 - length) % 2;
  // Tiles j = -n..n centred at centre + j lengths, the fewest that cover the grid.
  const int half_rest = (centre2 - intervals) / 2;  // columns from the centre tile's start to 0
  const int n = (half_rest + length - 1) / length;
  if (n < 1) return {WholeGrid(hf)};
  std::vector<TerrainTile> tiles;
  for (int j = -n; j <= n; ++j) {
    TerrainTile t;
    t.col_begin = half_rest + j * length;
    t.cols = intervals + 1;
    // A centre j lengths off samples the texture shifted by j / phases of a period; the phase
    // index counts in quarters (or halves) of kTexturePhases so that names do not depend on the
    // spacing.
    t.phase = ((j % phases) + phases) % phases * (kTexturePhases / phases);
    t.placement = whole;
    t.placement.radius_x = 0.5 * intervals * hf.spacing;
    t.placement.p_WG.x() = whole.p_WG.x() + j * length * hf.spacing;
    tiles.push_back(t);
  }
  return tiles;
}

std::string TerrainTilesAssetMjcf(const Terrain& terrain) {
  const std::vector<TerrainTile> tiles = TerrainTiles(terrain.hfield);
  std::string xml = TerrainMaterialMjcf();
  char buf[512];
  // The rolled copies start flat (no marks: cheap to build); FillVisualTerrain copies the ground
  // texture into them.
  for (int p = 1; p < kTexturePhases; ++p) {
    std::snprintf(buf, sizeof(buf),
                  "<texture name=\"%s\" type=\"2d\" builtin=\"flat\" width=\"%d\" "
                  "height=\"%d\" rgb1=\"0 0 0\" rgb2=\"0 0 0\"/>\n"
                  "<material name=\"%s\" texture=\"%s\" texrepeat=\"%.3f %.3f\" "
                  "texuniform=\"true\"/>\n",
                  PhaseTextureName(p).c_str(), kTerrainTextureSize, kTerrainTextureSize,
                  PhaseMaterialName(p).c_str(), PhaseTextureName(p).c_str(), kTerrainTexRepeat,
                  kTerrainTexRepeat);
    xml += buf;
  }
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const HfieldPlacement& p = tiles[k].placement;
    std::snprintf(buf, sizeof(buf),
                  "<hfield name=\"%s\" nrow=\"%d\" ncol=\"%d\" size=\"%.6f %.6f %.6f %.6f\"/>\n",
                  TileName(k).c_str(), terrain.hfield.rows, tiles[k].cols, p.radius_x, p.radius_y,
                  p.elevation_z, p.base_z);
    xml += buf;
  }
  return xml;
}

std::string TerrainTilesGeomMjcf(const Terrain& terrain) {
  const std::vector<TerrainTile> tiles = TerrainTiles(terrain.hfield);
  std::string xml;
  char buf[512];
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const Vec3& p = tiles[k].placement.p_WG;
    const std::string name = TileName(k);
    std::snprintf(buf, sizeof(buf),
                  "<geom name=\"%s\" type=\"hfield\" hfield=\"%s\" material=\"%s\" "
                  "pos=\"%.9g %.9g %.9g\" contype=\"0\" conaffinity=\"0\"/>\n",
                  name.c_str(), name.c_str(), PhaseMaterialName(tiles[k].phase).c_str(), p.x(),
                  p.y(), p.z());
    xml += buf;
  }
  return xml;
}

namespace {

// Texture phase p: the ground texture rolled by p / kTexturePhases of its width, so that a tile
// whose centre lies p quarter periods further along x than the ground's reference centre
// (s lower by p / kTexturePhases) samples the texels the single hfield shows there.
bool FillRolledTextures(mjModel* m, std::string* error) {
  const int base = mj_name2id(m, mjOBJ_TEXTURE, kTerrainTextureName);
  for (int p = 1; p < kTexturePhases; ++p) {
    const int id = mj_name2id(m, mjOBJ_TEXTURE, PhaseTextureName(p).c_str());
    if (id < 0) continue;
    const int w = base >= 0 ? m->tex_width[base] : 0;
    const int h = base >= 0 ? m->tex_height[base] : 0;
    if (base < 0 || m->tex_width[id] != w || m->tex_height[id] != h || w % kTexturePhases != 0) {
      *error = "texture '" + PhaseTextureName(p) + "' of the visual MJCF is not a copy of '" +
               kTerrainTextureName + "'";
      return false;
    }
    const int shift = p * (w / kTexturePhases);
    const mjtByte* src = m->tex_rgb + m->tex_adr[base];
    mjtByte* dst = m->tex_rgb + m->tex_adr[id];
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c) {
        const int from = (c + shift) % w;
        for (int k = 0; k < 3; ++k) {
          dst[3 * (static_cast<std::size_t>(r) * w + c) + k] =
              src[3 * (static_cast<std::size_t>(r) * w + from) + k];
        }
      }
    }
  }
  return true;
}

}  // namespace

bool FillVisualTerrain(const Terrain& terrain, mjModel* m, std::string* error) {
  const Heightfield& hf = terrain.hfield;
  const int single = mj_name2id(m, mjOBJ_HFIELD, kTerrainHfieldName);
  if (single >= 0) {
    if (m->hfield_nrow[single] != hf.rows || m->hfield_ncol[single] != hf.cols) {
      *error = "hfield 'terrain' of the visual MJCF is not the terrain's grid";
      return false;
    }
    FillHeightfield(terrain, m, single);
  }
  const std::vector<TerrainTile> tiles = TerrainTiles(hf);
  const HfieldPlacement whole = PlaceHeightfield(hf);
  const double z0 = hf.MinHeight();
  for (std::size_t k = 0;; ++k) {
    const int id = mj_name2id(m, mjOBJ_HFIELD, TileName(k).c_str());
    if (id < 0) break;
    if (k >= tiles.size() || m->hfield_nrow[id] != hf.rows || m->hfield_ncol[id] != tiles[k].cols) {
      *error =
          "hfield '" + TileName(k) + "' of the visual MJCF is not a tile of the terrain's grid";
      return false;
    }
    float* data = m->hfield_data + m->hfield_adr[id];
    for (int r = 0; r < hf.rows; ++r) {
      for (int c = 0; c < tiles[k].cols; ++c) {
        // Past the grid's ends the edge heights continue, as the grid's own margin does.
        const int col = std::clamp(tiles[k].col_begin + c, 0, hf.cols - 1);
        const double h = hf.heights[static_cast<std::size_t>(r) * hf.cols + col];
        data[static_cast<std::size_t>(r) * tiles[k].cols + c] =
            static_cast<float>((h - z0) / whole.elevation_z);
      }
    }
  }
  return FillRolledTextures(m, error);
}

}  // namespace weaver::sim
