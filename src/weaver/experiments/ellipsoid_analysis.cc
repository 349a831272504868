#include "weaver/experiments/ellipsoid_analysis.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "weaver/common/angles.h"

namespace weaver::experiments {

namespace {

/// Where the body stands and the feet point for one variant on one terrain.
struct Stance {
  double body_roll = 0.0, body_pitch = 0.0;  ///< attitude of B w.r.t. gravity [rad]
  Mat3 R_pattern = Mat3::Identity();
  Vec2 com_shift_G = Vec2::Zero();
  PerLeg<kinematics::FootOrientation> orientation{};
};

/// The inclination controller's output for `terrain`, as the control tick would settle on it:
/// gravity taken at the body's reference attitude, aligners at the nominal stance feet. With
/// inclination control off the body lies parallel to the terrain and every tarsus is vertical.
Stance StanceOf(const model::RobotModel& model, const StrokeVariant& variant,
                const control::TerrainInclination& terrain) {
  Stance st;
  if (!variant.inclination_enabled) {
    st.body_roll = terrain.roll;
    st.body_pitch = terrain.pitch;
    return st;
  }
  const control::InclinationController controller(variant.inclination, model);
  control::InclinationInput in;
  in.terrain = terrain;
  in.body_height = model.config().stance.height;
  for (LegId leg : kAllLegs) in.p_BF[leg] = model.p_BF_stance(leg);
  control::InclinationOutput out;
  // The references do not depend on the measured attitude: a first pass finds them, the
  // second aligns the feet with gravity at them (SetTerrain's reading).
  controller.Update(in, &out);
  in.body_roll = out.body_roll_ref;
  in.body_pitch = out.body_pitch_ref;
  controller.Update(in, &out);
  st.body_roll = out.body_roll_ref;
  st.body_pitch = out.body_pitch_ref;
  st.R_pattern = out.R_pattern;
  st.com_shift_G = out.com_shift_G;
  st.orientation = out.foot_orientation;
  return st;
}

/// Semi-axes and major-axis angle of the 2x2 shape matrix M of an ellipse {M^(1/2) u, |u|<=1}.
void EllipseOf(const Eigen::Matrix2d& M, StrokePoint* p) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(M);
  const Eigen::Vector2d lambda = eig.eigenvalues();  // ascending
  p->ellipse_major = std::sqrt(std::max(0.0, lambda(1)));
  p->ellipse_minor = std::sqrt(std::max(0.0, lambda(0)));
  Eigen::Vector2d axis = eig.eigenvectors().col(1);
  if (axis.x() < 0.0) axis = -axis;
  p->ellipse_angle = std::atan2(axis.y(), axis.x());
  if (p->ellipse_angle <= -kPi / 2 + 1e-12) p->ellipse_angle += kPi;
}

/// One stroke point: IK, Jacobian, (2), alignment, torque per newton and the projected ellipse.
StrokePoint PointOf(const model::RobotModel& model, const Stance& st, LegId leg, double s,
                    bool fall_line_is_y) {
  StrokePoint p;
  p.s = s;
  const Mat3 R_GB = FromRollPitchYaw({st.body_roll, st.body_pitch, 0.0});
  const Pose3& X_BL = model.X_BL(leg);
  // Comply's stance pattern: nominal foot plus stroke, against the CoM shift, turned.
  Vec3 p_BF = model.p_BF_stance(leg) + Vec3(s, 0.0, 0.0);
  p_BF.x() -= st.com_shift_G.x();
  p_BF.y() -= st.com_shift_G.y();
  p_BF = st.R_pattern * p_BF;
  const Vec3 p_LF = X_BL.inverse() * p_BF;
  const kinematics::IkResult ik =
      kinematics::SolveLegIk(model.leg_geometry(), p_LF, st.orientation[leg]);
  p.status = ik.status;
  p.q = ik.q;
  const Mat65 J = kinematics::FootJacobian(model.leg_geometry(), ik.q);
  const kinematics::Manipulability m = kinematics::ComputeManipulability(J);
  p.sigma = m.singular_values;
  p.volume = m.volume;
  const Mat3 R_LG = X_BL.linear().transpose() * R_GB.transpose();
  const Vec3 g_L = R_LG * Vec3(0.0, 0.0, -1.0);
  p.alignment = std::abs(m.strongest_force_axis().dot(g_L));
  const Vec5 tau = J.topRows<3>().transpose() * g_L;
  p.torque_per_newton = tau.norm();
  p.torque_per_newton_by_joint = tau.cwiseAbs();
  // Force ellipsoid in L: f = U diag(1/sigma) u, |u| <= 1 (tau = J_v^T f, |tau| <= 1). Its
  // shadow on the plane P (3x2, in G) has the shape matrix P^T R_GL A A^T R_LG P.
  Mat3 A = m.axes;
  for (int i = 0; i < 3; ++i) A.col(i) /= std::max(m.singular_values(i), 1e-9);
  const Mat3 R_GL = R_LG.transpose();
  Eigen::Matrix<double, 3, 2> P = Eigen::Matrix<double, 3, 2>::Zero();
  P(fall_line_is_y ? 1 : 0, 0) = 1.0;
  P(2, 1) = 1.0;
  const Eigen::Matrix<double, 2, 3> PR = P.transpose() * R_GL * A;
  EllipseOf(PR * PR.transpose(), &p);
  const Vec3 p_GF = R_GB * p_BF;
  p.p_plane = Vec2(fall_line_is_y ? p_GF.y() : p_GF.x(), p_GF.z());
  return p;
}

}  // namespace

std::vector<StrokeAnalysis> AnalyseStanceStrokes(const model::RobotModel& model,
                                                 const StrokeRequest& request) {
  if (request.profile != "up" && request.profile != "cross") {
    throw std::invalid_argument("stroke analysis: profile '" + request.profile +
                                "' is not one of {up, cross}");
  }
  if (request.points < 2) {
    throw std::invalid_argument("stroke analysis: points " + std::to_string(request.points) +
                                " must be >= 2");
  }
  for (double a : request.slopes_deg) {
    if (!(a >= 0.0 && a <= 60.0)) {
      throw std::invalid_argument("stroke analysis: slope " + std::to_string(a) +
                                  " deg is outside [0, 60]");
    }
  }
  const bool cross = request.profile == "cross";
  std::vector<StrokeAnalysis> out;
  for (const StrokeVariant& variant : request.variants) {
    for (double slope_deg : request.slopes_deg) {
      // Up: the plane rises along +x_G; cross: towards +y_G (sim/scenario.h SlopeProfile).
      const double t = std::tan(DegToRad(slope_deg));
      const control::TerrainInclination terrain =
          cross ? control::InclinationFromPlane(0.0, t) : control::InclinationFromPlane(t, 0.0);
      const Stance st = StanceOf(model, variant, terrain);
      for (LegId leg : request.legs) {
        StrokeAnalysis a;
        a.variant = variant.name;
        a.slope_deg = slope_deg;
        a.profile = request.profile;
        a.leg = leg;
        a.orientation = st.orientation[leg];
        a.body_roll = st.body_roll;
        a.body_pitch = st.body_pitch;
        int reached = 0;
        for (int k = 0; k < request.points; ++k) {
          const double s = request.stroke_half_length *
                           (1.0 - 2.0 * static_cast<double>(k) / (request.points - 1));
          a.points.push_back(PointOf(model, st, leg, s, cross));
          const StrokePoint& p = a.points.back();
          a.alignment_mean += p.alignment / request.points;
          a.volume_mean += p.volume / request.points;
          a.torque_per_newton_mean += p.torque_per_newton / request.points;
          reached += p.status == kinematics::IkStatus::kReached ? 1 : 0;
        }
        a.reached_share = static_cast<double>(reached) / request.points;
        out.push_back(std::move(a));
      }
    }
  }
  return out;
}

std::string StrokeAnalysesToJson(const std::vector<StrokeAnalysis>& analyses,
                                 const StrokeRequest& request) {
  using nlohmann::json;
  json list = json::array();
  for (const StrokeAnalysis& a : analyses) {
    json points = json::array();
    for (const StrokePoint& p : a.points) {
      json by_joint = json::object();
      for (std::size_t j = 0; j < kJointsPerLeg; ++j) {
        by_joint[kJointNames[j]] = p.torque_per_newton_by_joint(static_cast<Eigen::Index>(j));
      }
      points.push_back({{"s_m", p.s},
                        {"ik_exact", p.status == kinematics::IkStatus::kReached},
                        {"sigma", {p.sigma.x(), p.sigma.y(), p.sigma.z()}},
                        {"volume", p.volume},
                        {"alignment", p.alignment},
                        {"torque_per_newton", p.torque_per_newton},
                        {"torque_per_newton_by_joint", by_joint},
                        {"ellipse",
                         {{"major", p.ellipse_major},
                          {"minor", p.ellipse_minor},
                          {"angle_rad", p.ellipse_angle}}},
                        {"foot_plane_m", {p.p_plane.x(), p.p_plane.y()}}});
    }
    list.push_back({{"variant", a.variant},
                    {"slope_deg", a.slope_deg},
                    {"profile", a.profile},
                    {"leg", kLegNames[Idx(a.leg)]},
                    {"delta_d", a.orientation.delta},
                    {"beta_d", a.orientation.beta},
                    {"body_roll", a.body_roll},
                    {"body_pitch", a.body_pitch},
                    {"alignment_mean", a.alignment_mean},
                    {"volume_mean", a.volume_mean},
                    {"torque_per_newton_mean", a.torque_per_newton_mean},
                    {"ik_exact_share", a.reached_share},
                    {"points", points}});
  }
  json j = {{"what",
             "paper sec 3.2 along one stance stroke: manipulability (2), |strongest force axis . "
             "gravity|, joint torque norm per newton of foot force along gravity"},
            {"profile", request.profile},
            {"stroke_half_length_m", request.stroke_half_length},
            {"strokes", list}};
  return j.dump(2) + "\n";
}

}  // namespace weaver::experiments
