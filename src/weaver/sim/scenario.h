#pragma once
/// Terrain course description read from a scenario YAML file (DESIGN.md "Scenario files").
/// Segments are laid end to end along +x of W from x = 0; the course is centred on y = 0.
/// BuildTerrain (terrain.h) turns a Scenario into heights, grass and ground truth.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "weaver/common/types.h"
#include "weaver/stack/faults.h"

namespace weaver::sim {

/// Kind of ground of one segment.
enum class SegmentType { kFlat, kSlope, kBlocks, kRough };

/// Name of a segment type as written in scenario files ("flat", "slope", "blocks", "rough").
const char* SegmentTypeName(SegmentType type);

/// Shape of a slope segment.
enum class SlopeProfile {
  kRidge,  ///< up to the middle, then down again (the testbed's B)
  kUp,     ///< rises over the whole length; the following segments continue at the top
  kDown,   ///< falls over the whole length; the following segments continue at the bottom
  kCross,  ///< inclined across the course (walked traversing the slope): the ground rises
           ///< towards +y, the centre line stays level; the cross inclination twists in from
           ///< and out to level over kCrossTwistLength at either end
};
/// Names of SlopeProfile in scenario files (index = enumerator).
inline constexpr const char* kSlopeProfileNames[] = {"ridge", "up", "down", "cross"};
/// Length over which a cross slope twists from level to its angle and back [m] (at most a
/// third of the segment).
inline constexpr double kCrossTwistLength = 0.5;

/// Grass over a segment: seen by cameras, not stood on, resists leg motion.
struct GrassSpec {
  double height = 0.25;    ///< blade height above the ground [m], range (0, 1.5]
  double density = 400.0;  ///< blades per m^2, range [1, 20000]
  double drag = 2.0;       ///< viscous drag on a leg link moving through grass [N s/m], [0, 100]
  /// Flexural rigidity EI of one stem [N m^2], [0, 1]. Estimate, not a measured figure: a
  /// 2 mm solid culm (I = pi d^4 / 64 = 7.9e-13 m^4) of E ~ 1 GPa, the order of the fibrous
  /// grass tissue of Vincent (1982, J Mater Sci 17:856). 0 turns the elastic stems off.
  double stem_rigidity = 7.9e-4;
  /// Deflection angle at which a bent stem slides off a leg [deg], (0, 80] (chosen: 45).
  double slip_angle_deg = 45.0;
};

/// Loose stones lying on a segment: free rigid bodies in the physics, which roll, slide and
/// tip when a foot lands on them (issue 9 item 3). Ellipsoids with axes drawn uniformly in
/// [size_min, size_max], uniform yaw, uniform position over the segment's width.
struct StonesSpec {
  double density = 10.0;   ///< stones per m^2 of the segment, range [0.1, 200]
  double size_min = 0.02;  ///< smallest axis (diameter) [m], range [0.005, 0.2]
  double size_max = 0.05;  ///< largest axis (diameter) [m], range [size_min, 0.3]
  /// Rock density [kg/m^3], range [1000, 4000]: 2650, the specific gravity 2.65 of quartz and
  /// most soil solids (Das, Principles of Geotechnical Engineering, table of G_s).
  double rock_density = 2650.0;
};

/// One segment of a course. Only the parameters of its type are meaningful.
struct SegmentSpec {
  std::string name;
  SegmentType type = SegmentType::kFlat;
  double length = 1.0;                          ///< along x [m]
  std::string surface;                          ///< friction preset (see SurfaceFriction)
  double friction = 1.0;                        ///< sliding friction of `surface` [-]
  double angle_deg = 0.0;                       ///< slope: inclination of the ramp(s) [deg]
  SlopeProfile profile = SlopeProfile::kRidge;  ///< slope: shape
  double max_height = 0.0;                      ///< blocks, rough: maximum height difference [m]
  double block_size = 0.0;                      ///< blocks: edge of the square block grid [m]
  /// blocks: largest height difference between neighbouring blocks, and between a block and
  /// the floor at the segment ends [m]; defaults to max_height (no bound).
  double max_step = 0.0;
  double feature_size = 0.0;  ///< rough: horizontal size of the bumps [m]
  std::optional<GrassSpec> grass;
  std::optional<StonesSpec> stones;  ///< any type: loose stones on top of the relief
};

/// One entry of a scenario's `faults:` section (issue 14): a fault the runner injects through
/// stack::FaultInjector. Keys: kind, at [s] or segment (name: starts when the body enters
/// it), duration [s] (default: to the end), target (bus 0-1, servo 0-29 or leg 1-6, by kind),
/// magnitude (camera_noise sigma [grey levels], imu_bias [rad/s], out_of_range reading [rad]).
struct ScheduledFault {
  stack::FaultSpec spec;  ///< at_x is resolved from `segment` by the runner
  std::string segment;    ///< start when the body enters this segment ("" = at spec.at_s)
};

/// A whole course as read from its file.
struct Scenario {
  std::string name;
  std::string source;   ///< file path, or "builtin:NAME"
  double width = 0.91;  ///< course width [m]
  std::uint32_t seed = 0;
  std::vector<Vec2> waypoints;  ///< [m] in W
  std::vector<SegmentSpec> segments;
  std::vector<ScheduledFault> faults;  ///< faults to inject (optional section)
  /// Total length of the course [m].
  double length() const;
};

/// Sliding friction coefficient of a surface preset, or nullopt for an unknown name.
/// Presets: plastic 0.6, wood 0.7, soil 0.8, concrete 0.8, sand 0.58, gravel 0.84, rubber 1.0
/// (sand and gravel from their friction angles, see scenario.cc).
std::optional<double> SurfaceFriction(std::string_view surface);

/// Names of the surface presets, comma separated (for messages).
std::string SurfaceNames();

/// Parses scenario YAML text strictly. Throws ConfigError (weaver/common/config.h) listing every
/// problem (unknown key, missing key, wrong type, out-of-range value, unknown segment type or
/// surface) with its key path (e.g. `segments[2].max_height`) and value; `source` names the file.
Scenario ParseScenario(const std::string& text, const std::string& source);

/// Loads a built-in course by name ("testbed", "grass") or a user's scenario file by path.
/// An exact built-in name wins; write "./testbed" for a local file of that name.
/// Throws ConfigError for an unreadable file or a bad scenario.
Scenario LoadScenario(const std::string& name_or_path);

/// Names of the built-in courses.
std::vector<std::string> BuiltinScenarioNames();

/// YAML text of a built-in course (embedded at build time), or empty if there is none.
std::string_view BuiltinScenarioText(std::string_view name);

}  // namespace weaver::sim
