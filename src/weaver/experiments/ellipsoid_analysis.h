#pragma once
/// The analysis of paper sec 3.2 along one stance stroke: for a leg whose foot moves from the
/// front to the rear end of its stroke at stance height, on level ground and on slopes, the
/// manipulability (2), how well the force ellipsoid's longest axis lines up with gravity, and
/// the joint torque the leg spends per newton of foot force along gravity, for each foot
/// orientation law of the slope experiment (issue 12 item 5). Deterministic, from the robot
/// model alone: no simulation.
///
/// How the foot is placed follows the controller (stack/controller.h Comply): the stance
/// pattern is the nominal stance foot plus the stroke offset along x_B, shifted against the
/// inclination controller's CoM shift and turned by its R_pattern; the body stands at the
/// controller's reference attitude (with inclination control off: parallel to the slope); the
/// foot orientation is the inclination controller's (control::InclinationController::Update,
/// called read-only, at the nominal stance feet as in the control tick), or the vertical
/// tarsus. The IK is SolveLegIk with that orientation; a point where it is not exact is marked
/// (the controller then blends towards the vertical tarsus, which this analysis does not).

#include <string>
#include <vector>

#include "weaver/common/types.h"
#include "weaver/control/inclination_controller.h"
#include "weaver/kinematics/leg_kinematics.h"
#include "weaver/model/leg_id.h"
#include "weaver/model/robot_model.h"

namespace weaver::experiments {

/// One foot orientation law, as a set of the slope experiment configures it.
struct StrokeVariant {
  std::string name;                        ///< set name, e.g. "aligned"
  control::InclinationConfig inclination;  ///< inclination.* of the set
  bool inclination_enabled = true;         ///< controller.inclination_enabled of the set
};

/// The leg at one point of its stroke.
struct StrokePoint {
  double s = 0.0;  ///< foot offset along x_B from the nominal stance [m]: + front, - rear
  kinematics::IkStatus status = kinematics::IkStatus::kReached;  ///< of SolveLegIk there
  Vec5 q = Vec5::Zero();                                         ///< joint angles [rad]
  Vec3 sigma = Vec3::Zero();  ///< singular values of J_v, sigma_1 >= sigma_3 [m/rad]
  double volume = 0.0;        ///< (2): 4/3 pi sigma_1 sigma_2 sigma_3 [m^3]
  double alignment = 0.0;     ///< |strongest force axis . g_hat| in [0, 1] [-]
  /// ||J_v^T g_hat||: joint torque norm that holds one newton of foot force along gravity
  /// [N m / N]; sigma_3 when alignment is 1, at most sigma_1.
  double torque_per_newton = 0.0;
  /// Per joint |(J_v^T g_hat)_j|, coxa..tarsus [N m / N].
  Vec5 torque_per_newton_by_joint = Vec5::Zero();
  /// The force ellipsoid {f : ||J_v^T f|| <= 1} projected on the vertical plane of the slope's
  /// fall line: (x_G, z_G) for "up", (y_G, z_G) for "cross" (G gravity-aligned with the yaw of
  /// B, z_G up): semi-axes [N per N m of torque norm] and the angle of the major axis from the
  /// horizontal axis towards z_G [rad], in (-pi/2, pi/2].
  double ellipse_major = 0.0, ellipse_minor = 0.0, ellipse_angle = 0.0;
  Vec2 p_plane = Vec2::Zero();  ///< the foot in that plane relative to the body origin [m]
};

/// One leg's stroke for one variant on one slope.
struct StrokeAnalysis {
  std::string variant;     ///< StrokeVariant::name
  double slope_deg = 0.0;  ///< terrain inclination [deg]
  std::string profile;     ///< "up" (rising along +x) or "cross" (rising towards +y)
  LegId leg = LegId::kLeftFront;
  kinematics::FootOrientation orientation;   ///< (delta_d, beta_d) the IK was given
  double body_pitch = 0.0, body_roll = 0.0;  ///< attitude of B w.r.t. gravity [rad]
  std::vector<StrokePoint> points;           ///< front to rear
  /// Means over the points [-, m^3, N m / N]; the share of points where the IK was exact.
  double alignment_mean = 0.0, volume_mean = 0.0, torque_per_newton_mean = 0.0;
  double reached_share = 0.0;
};

/// What to analyse.
struct StrokeRequest {
  std::vector<StrokeVariant> variants;
  std::vector<double> slopes_deg = {0.0, 20.0, 30.0};  ///< terrain angles [deg], each in [0, 60]
  std::string profile = "up";                          ///< "up" or "cross"
  std::vector<LegId> legs = {kAllLegs.begin(), kAllLegs.end()};
  double stroke_half_length = 0.08;  ///< the foot moves from +this to -this along x_B [m]
  int points = 9;                    ///< samples along the stroke (>= 2)
};

/// The sec 3.2 analysis for every variant x slope x leg of `request`, in that nesting order.
/// Throws std::invalid_argument naming the bad value for an unknown profile, a slope outside
/// [0, 60] deg or fewer than two points.
std::vector<StrokeAnalysis> AnalyseStanceStrokes(const model::RobotModel& model,
                                                 const StrokeRequest& request);

/// The analysis as JSON text (force_ellipsoid.json of a slope experiment).
std::string StrokeAnalysesToJson(const std::vector<StrokeAnalysis>& analyses,
                                 const StrokeRequest& request);

}  // namespace weaver::experiments
