#pragma once
/// Inclination controller (paper sec 4.2.3, Appendix A). Bjelonic et al. (2016), which holds
/// its details, is not available to us; this is our design, built from what sec 4.2.3 states:
/// the body partially follows the terrain inclination, the CoM is shifted uphill to raise the
/// NESM, and each foot's force ellipsoid is aligned with gravity through (delta_d, beta_d).

#include <array>

#include "weaver/common/config.h"
#include "weaver/common/types.h"
#include "weaver/control/alignment_table.h"
#include "weaver/kinematics/leg_kinematics.h"
#include "weaver/model/leg_id.h"
#include "weaver/model/robot_model.h"

namespace weaver::control {

/// How the feet are oriented (inclination.foot_orientation).
enum class FootOrientationMode {
  kAligned = 0,   ///< the paper: (delta_d, beta_d) align the force ellipsoid with gravity
  kVertical = 1,  ///< tarsus held vertical in the leg frame, what a position-only leg does
};
/// Names of FootOrientationMode in config files (index = enumerator).
inline constexpr std::array<const char*, 2> kFootOrientationModeNames = {"aligned", "vertical"};

/// Parameters of the inclination controller (YAML section "inclination").
struct InclinationConfig {
  double k_p1 = 0.35;              ///< body pitch / terrain pitch [-] (Appendix A)
  double k_r1 = 0.35;              ///< body roll / terrain roll [-] (Appendix A)
  double k_p2 = 0.75;              ///< CoM shift along x_G / h tan(terrain slope along x_G) [-]
  double k_r2 = 0.75;              ///< CoM shift along y_G / h tan(terrain slope along y_G) [-]
  double max_terrain_angle = 0.6;  ///< terrain angles are clamped to +- this [rad] (34 deg)
  double max_body_tilt = 0.26;     ///< bound on the desired body roll and pitch [rad] (15 deg)
  double max_com_shift = 0.06;     ///< bound on each CoM shift component [m]
  /// Node spacing of the foot-alignment tables over the body's reference roll and pitch [rad]
  /// (control/alignment_table.h). Chosen: 0.03 (1.7 deg), where the interpolated orientation
  /// scores within 0.01 of the exact search's (AlignmentTableTest); the tables are solved at
  /// construction (15 x 15 nodes per leg at the shipped bounds).
  double align_table_step = 0.03;
  /// Foot orientation of every leg: the paper's gravity-aligned force ellipsoid (sec 3.2, 4.2.3)
  /// or the vertical tarsus, for comparing what the fifth joint buys (issue 12).
  FootOrientationMode foot_orientation = FootOrientationMode::kAligned;
  /// The aligned orientation must stay reachable (IK exact) with the foot this far from its
  /// nominal stance position along x_B both ways [m] (issue 12). Chosen: 0.08, half the
  /// largest stroke the stride generator commands (gait.max_stride_length 0.16 m).
  double align_reach_x = 0.08;
  /// ... and this far along z_B both ways [m]. Chosen: 0.03, half the impedance deflection
  /// bound (impedance.max_deflection 0.06 m), which is rarely used in full.
  double align_reach_z = 0.03;

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    v.Field("k_p1", k_p1, {"-", {0.0, 1.0}, "desired body pitch per terrain pitch"});
    v.Field("k_r1", k_r1, {"-", {0.0, 1.0}, "desired body roll per terrain roll"});
    v.Field("k_p2", k_p2, {"-", {0.0, 2.0}, "CoM shift along x_G per h tan(slope along x_G)"});
    v.Field("k_r2", k_r2, {"-", {0.0, 2.0}, "CoM shift along y_G per h tan(slope along y_G)"});
    v.Field("max_terrain_angle", max_terrain_angle,
            {"rad", {0.0, 1.5}, "terrain roll/pitch inputs are clamped to this"});
    v.Field("max_body_tilt", max_body_tilt,
            {"rad", {0.0, 1.0}, "bound on the desired body roll and pitch"});
    v.Field("max_com_shift", max_com_shift,
            {"m", {0.0, 0.3}, "bound on each horizontal CoM shift component"});
    v.Field("align_table_step", align_table_step,
            {"rad", {0.001, 0.2}, "node spacing of the foot alignment tables over body attitude"});
    v.Field("align_reach_x", align_reach_x,
            {"m", {0.0, 0.2}, "aligned orientation reachable this far along x_B from stance"});
    v.Field("align_reach_z", align_reach_z,
            {"m", {0.0, 0.1}, "aligned orientation reachable this far along z_B from stance"});
    v.Enum("foot_orientation", foot_orientation, kFootOrientationModeNames,
           "aligned (force ellipsoid along gravity, the paper) or vertical (tarsus vertical)");
  }
};

/// Terrain inclination of the fitted foot-tip plane z = a x + b y + c (14) in the
/// gravity-aligned body frame G, as an ATTITUDE: the roll and pitch, in the same z-y-x
/// convention as the body attitude (angles.h), of a frame whose x-y plane is the terrain plane
/// and whose x axis lies in the x_G-z_G plane. A body with roll = terrain roll and pitch =
/// terrain pitch is parallel to the terrain. Uphill along +x_G (a > 0) is a negative pitch.
/// The paper's features are slopes, not attitudes: f_p2 = atan(a) and f_p3 = atan(b)
/// (perception/plane_fit.h, the one definition), so pitch = -f_p2 and
/// roll = atan(b cos(pitch)) (= f_p3 on a plane without slope along x_G).
struct TerrainInclination {
  double pitch = 0.0;  ///< attitude pitch of the terrain [rad] = -atan(a) = -f_p2
  double roll = 0.0;   ///< attitude roll of the terrain [rad] = atan(b cos(pitch))
};

/// The inclination angles of the plane z = a x + b y + c in G (see TerrainInclination).
TerrainInclination InclinationFromPlane(double a, double b);

/// Inverse of InclinationFromPlane: slopes (a, b) = (dz/dx, dz/dy) of the plane in G [-].
Vec2 PlaneSlopes(const TerrainInclination& terrain);

/// Inputs of one update.
struct InclinationInput {
  TerrainInclination terrain;  ///< from proprioceptive perception
  double body_roll = 0.0;      ///< measured (IMU) body roll w.r.t. gravity [rad]
  double body_pitch = 0.0;     ///< measured (IMU) body pitch w.r.t. gravity [rad]
  double body_height = 0.22;   ///< CoM height above the feet, h of the CoM shift [m]
  PerLeg<Vec3> p_BF{};         ///< (nominal) stance foot positions in B [m]
};

/// Outputs of one update.
struct InclinationOutput {
  double body_roll_ref = 0.0;       ///< k_r1 terrain roll, bounded [rad]
  double body_pitch_ref = 0.0;      ///< k_p1 terrain pitch, bounded [rad]
  Vec2 com_shift_G = Vec2::Zero();  ///< uphill CoM shift in the horizontal plane of G [m]
  PerLeg<kinematics::FootOrientation> foot_orientation{};  ///< (delta_d, beta_d) for the IK
  bool limited = false;                                    ///< an input or output hit its bound
  /// Rotation applied to the stance pattern in B so that the body takes the reference attitude
  /// relative to the terrain plane: R_pattern = R(body ref)^T R(terrain) (identity on level
  /// ground) [-].
  Mat3 R_pattern = Mat3::Identity();
};

/// The inclination controller. For terrain slopes (a, b) = PlaneSlopes(terrain):
///  - body attitude reference: roll = k_r1 terrain.roll, pitch = k_p1 terrain.pitch;
///  - CoM shift in G: (k_p2 h a, k_r2 h b). On a slope of angle theta a body standing square to
///    the terrain puts its CoM's gravity projection h tan(theta) downhill of the support
///    polygon's centre; the shift moves it back uphill by the fraction k_2;
///  - foot orientation: AlignForceEllipsoid at each foot with gravity expressed in that leg's
///    frame, R_LG g = R_BL^T R_GB^T (0, 0, -1), R_GB = Ry(pitch) Rx(roll) from the IMU.
/// Update() allocates nothing and never throws.
///
/// Inside the control tick the controller uses the tabulated form instead: SetTerrain() applies
/// the law with gravity taken at the body reference attitude (not the noisy measured one) and
/// the nominal stance feet, and looks the foot orientations up in per-leg tables of the exact
/// search over that attitude (AlignmentTable), solved at construction. SetTerrain() allocates
/// nothing and never throws.
class InclinationController {
 public:
  /// Solves the per-leg alignment tables at the nominal stance feet over the reference
  /// attitudes the law can command, and sets up level ground (setup: one pattern search per
  /// node and leg, see InclinationConfig::align_table_step).
  InclinationController(const InclinationConfig& config, const model::RobotModel& model);

  /// The whole law for one input, blocking (~3 ms: the stance workspace is searched at the
  /// given feet): the reference for tests and tools.
  void Update(const InclinationInput& input, InclinationOutput* out) const;

  /// A new terrain estimate: references, CoM shift, R_pattern and the foot orientations (table
  /// lookups at the reference attitude). `body_height` is h of the CoM shift [m].
  void SetTerrain(const TerrainInclination& terrain, double body_height);
  /// The current output of the tabulated form (level ground after construction).
  const InclinationOutput& output() const { return output_; }
  /// The alignment table of `leg` (empty with foot_orientation vertical).
  const AlignmentTable& table(LegId leg) const { return tables_[Idx(leg)]; }

  /// The parameters.
  const InclinationConfig& config() const { return config_; }

 private:
  /// References, CoM shift and R_pattern for `input` (everything but the foot orientations).
  void ApplyLaw(const InclinationInput& input, InclinationOutput* out) const;

  InclinationConfig config_;
  model::LegGeometry geometry_;
  PerLeg<Pose3> X_BL_;
  std::array<AlignmentTable, kNumLegs> tables_;
  InclinationOutput output_;
};

}  // namespace weaver::control
