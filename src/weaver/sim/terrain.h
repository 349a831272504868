#pragma once
/// Terrain of a course, as data the world builder and the sensors consume.
/// Generated from a Scenario by BuildTerrain (terrain.cc). World frame W: x along the course
/// (segments laid end to end from x = 0), z up, the course centred on y = 0.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "weaver/common/types.h"

namespace weaver::sim {

struct Scenario;

/// Flat ground added before the start and after the end of the course [m], so the robot never
/// walks off an edge of the heightfield.
inline constexpr double kCourseMarginX = 1.5;
/// Flat ground added on each side of the course [m].
inline constexpr double kCourseMarginY = 0.5;

/// Regular height grid covering the course and a margin around it.
struct Heightfield {
  int rows = 0;                 ///< samples along y
  int cols = 0;                 ///< samples along x
  double x_min = 0.0;           ///< world x of column 0 [m]
  double y_min = 0.0;           ///< world y of row 0 [m]
  double spacing = 0.01;        ///< grid spacing [m]
  std::vector<double> heights;  ///< row-major, rows*cols, world z [m]
  /// Height [m] at a world point by bilinear interpolation (clamped at the borders).
  double HeightAt(double x, double y) const;
  double MinHeight() const;
  double MaxHeight() const;
};

/// Grass over part of the course: seen by cameras, not stood on, resists leg motion.
struct GrassPatch {
  double x_begin = 0.0;        ///< [m]
  double x_end = 0.0;          ///< [m]
  double height = 0.0;         ///< blade height above the ground [m]
  double density = 0.0;        ///< blades per m^2
  double drag = 0.0;           ///< viscous drag on a leg link moving through grass [N s/m]
  double stem_rigidity = 0.0;  ///< flexural rigidity EI of one stem [N m^2] (grass.h)
  double slip_angle = 0.0;     ///< stem deflection angle at which it slides off a leg [rad]
};

/// One loose stone (a free ellipsoid in the physics), where it is placed at the start.
struct Stone {
  Vec3 p_W = Vec3::Zero();        ///< centre, resting just above the relief [m]
  double yaw = 0.0;               ///< about z [rad]
  Vec3 half_size = Vec3::Zero();  ///< semi-axes [m]
  double mass = 0.0;              ///< [kg]
  double friction = 1.0;          ///< sliding friction of the segment's surface [-]
};

/// Ground truth of one segment for evaluation.
struct SegmentInfo {
  std::string name;
  std::string type;         ///< flat | slope | blocks | rough
  double x_begin = 0.0;     ///< [m]
  double x_end = 0.0;       ///< [m]
  double max_height = 0.0;  ///< maximum height difference of the relief [m]
  double roughness = 0.0;   ///< RMS deviation of the heights from their best-fit plane [m]
  double friction = 1.0;    ///< sliding friction coefficient of the surface
  bool has_grass = false;
};

/// A whole course.
struct Terrain {
  std::string name;
  double width = 0.91;  ///< course width [m]
  Heightfield hfield;
  std::vector<GrassPatch> grass;
  std::vector<Stone> stones;  ///< loose stones (free bodies), drawn with the relief
  std::vector<SegmentInfo> segments;
  std::vector<Vec2> waypoints;  ///< [m] in W
  /// Seed the relief and grass blades were drawn from: the scenario's own seed, or the run's
  /// terrain seed when BuildTerrain was given one.
  std::uint32_t seed = 0;
  bool seed_from_run = false;  ///< true when a run's terrain seed replaced the scenario's
  double length() const { return segments.empty() ? 0.0 : segments.back().x_end; }
  /// Index of the segment containing world x, or -1 outside the course.
  int SegmentAt(double x) const;
  /// Grass patch containing world x, or nullptr.
  const GrassPatch* GrassAt(double x) const;
};

/// Generates the course of `scenario` on a grid of `spacing` [m] (terrain.cc). Deterministic for
/// its seed: `terrain_seed` when given (a run's own terrain draw from the same segment
/// statistics), else the scenario's `seed`; Terrain::seed records which was used. Each segment
/// draws from its own stream, so editing one segment leaves the others unchanged. Relief lives
/// inside the course width only, except slopes, which span the whole grid width so that the ramp
/// has no side walls. Heights of flat ground are 0.
///   flat:   z = 0.
///   slope:  z = tan(angle) * min(x - x_begin, x_end - x): rises over the first half, falls over
///           the second.
///   blocks: square blocks on a block_size grid anchored at (x_begin, -width/2), flat tops,
///           vertical (sharp) sides. One random block, far enough from both ends, is exactly
///           max_height high; every other block is drawn uniformly, in raster order, from the
///           heights that keep each pair of neighbouring blocks, and the first and last row
///           against the floor (z = 0) at the segment ends, within max_step of each other. The
///           height difference is measured from the floor (SegmentInfo::max_height).
///   rough:  sum of Gaussian bumps (sigma = feature_size/2, 3 per feature_size^2, amplitudes
///           uniform in [-1, 1]), faded to 0 over feature_size at both segment ends, then
///           shifted and scaled so that its max - min over the segment is max_height.
///   stones (any type): round(density * length * width) ellipsoids (rounded pebbles and river
///           stones; a box on a heightfield makes MuJoCo generate dozens of contacts), each
///           axis uniform in [size_min, size_max], yaw uniform, centre uniform over the segment
///           (kept half the largest edge inside its ends and the course width), resting 2 mm above
///           the highest relief under its footprint; mass from rock_density. Drawn from a stream of
///           their own, so adding stones leaves the relief unchanged.
/// Throws std::invalid_argument if spacing is not in [0.002, 0.1] m.
Terrain BuildTerrain(const Scenario& scenario, double spacing = 0.01,
                     std::optional<std::uint32_t> terrain_seed = std::nullopt);

}  // namespace weaver::sim
