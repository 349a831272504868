// Inverse kinematics of the five-joint leg and the force-ellipsoid alignment (paper sec 3.2).
//
// Derivation of the closed form. Forward kinematics is
//   p_LF = Rz(q1) [ (coxa, 0, 0) + Rx(q2) (coxa_t + X, 0, Z) ],
//   X = femur cos(a3) + tibia cos(a4) + tarsus cos(a5),
//   Z = -(femur sin(a3) + tibia sin(a4) + tarsus sin(a5)),
// with cumulative pitches a3 = q3, a4 = q3 + q4, a5 = q3 + q4 + q5 = delta (Ry turns x to -z).
// Writing u = coxa_t + X and w = Z (the foot in the tilted leg plane relative to the coxa_t
// axis), Rx(q2) gives p_rot = Rz(-q1) p_LF = (coxa + u, -sin(q2) w, cos(q2) w). With beta = q2
// known:
//   w = p_z / cos(q2),
//   coxa + u = sqrt(p_x^2 + p_y^2 - (sin(q2) w)^2)   (Rz preserves the xy norm; positive root,
//                                                    the foot lies outside the coxa),
//   q1 = atan2(p_y, p_x) - atan2(-sin(q2) w, coxa + u).
// What remains is a planar three-link chain in the femur plane with target (u - coxa_t, w) and
// end-link angle delta. The wrist (tarsus joint) is target - tarsus (cos delta, -sin delta), and
// the femur/tibia pair reaches it by the law of cosines; we take the knee-up branch q4 >= 0.
// Finally q5 = delta - q3 - q4.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "weaver/common/angles.h"
#include "weaver/kinematics/leg_kinematics.h"

namespace weaver::kinematics {
namespace {

// |cos(beta)| below this makes w = p_z / cos(beta) meaningless (the leg plane is vertical
// through the coxa link, so the foot height cannot be set): treat as out of reach.
constexpr double kMinCosBeta = 1e-6;
// Slack on the reach tests so that targets produced by forward kinematics on the workspace
// boundary (rounding of order 1e-16 relative) still count as reached.
constexpr double kRadicandSlack = 1e-12;  // [m^2]
constexpr double kCosKneeSlack = 1e-9;

// Alignment search (AlignForceEllipsoid). A 7.5 deg delta grid and ~0.2 rad beta grid resolve
// the basins of |axis . g| seen over the workspace; the pattern search then refines to 1e-5 rad,
// far below servo resolution (0.088 deg = 1.5e-3 rad).
constexpr int kAlignGridDelta = 25;
constexpr int kAlignGridBeta = 9;
constexpr double kAlignMinStep = 1e-5;  // [rad]
constexpr int kAlignMaxIterations = 200;

double Clamp(double value, const model::JointLimit& limit, bool& clamped) {
  if (value < limit.min) {
    clamped = true;
    return limit.min;
  }
  if (value > limit.max) {
    clamped = true;
    return limit.max;
  }
  return value;
}

// Strongest force axis (unit, in L) at the IK solution for (p_LF, o); false when the IK is not
// exact within limits. Uses Eigen's closed-form 3x3 eigen-solver (a few times faster than the
// iterative one in ComputeManipulability); its ~1e-9 eigenvector error is far below the search
// resolution.
bool StrongestForceAxis(const model::LegGeometry& leg, const Vec3& p_LF, const FootOrientation& o,
                        Vec3* axis) {
  const IkResult ik = SolveLegIk(leg, p_LF, o);
  if (ik.status != IkStatus::kReached) {
    axis->setZero();
    return false;
  }
  const Mat35 J_v = FootJacobian(leg, ik.q).topRows<3>();
  Eigen::SelfAdjointEigenSolver<Mat3> eig;
  eig.computeDirect(J_v * J_v.transpose());
  // Eigenvalues ascending: column 0 is the smallest velocity axis, the strongest force axis.
  *axis = eig.eigenvectors().col(0);
  return true;
}

// |strongest force axis . g_hat| at the IK solution, or -1 when the IK is not exact in limits.
double AlignmentScore(const model::LegGeometry& leg, const Vec3& p_LF, const FootOrientation& o,
                      const Vec3& g_hat) {
  Vec3 axis;
  if (!StrongestForceAxis(leg, p_LF, o, &axis)) return -1.0;
  return std::abs(axis.dot(g_hat));
}

}  // namespace

IkResult SolveLegIk(const model::LegGeometry& leg, const Vec3& p_LF,
                    const FootOrientation& orientation) {
  const auto& lim = leg.limits;
  IkResult result;
  if (!p_LF.allFinite() || !std::isfinite(orientation.delta) || !std::isfinite(orientation.beta)) {
    bool unused = false;
    for (int i = 0; i < kJointsPerLeg; ++i) {
      result.q[i] = Clamp(0.0, lim[static_cast<std::size_t>(i)], unused);
    }
    result.status = IkStatus::kOutOfReach;
    return result;
  }
  bool clamped = false;
  bool out_of_reach = false;

  // Leg-plane tilt: beta is the coxa_t angle itself.
  const double q2 = Clamp(orientation.beta, lim[1], clamped);
  const double c2 = std::cos(q2), s2 = std::sin(q2);

  // Coxa yaw from the foot's distance to the coxa axis (see the derivation above).
  double c2_safe = c2;
  if (std::abs(c2) < kMinCosBeta) {
    out_of_reach = true;
    c2_safe = std::copysign(kMinCosBeta, c2);
  }
  const double sw = s2 * (p_LF.z() / c2_safe);
  double rho_sq = p_LF.x() * p_LF.x() + p_LF.y() * p_LF.y() - sw * sw;
  if (rho_sq < 0.0) {
    if (rho_sq < -kRadicandSlack) out_of_reach = true;
    rho_sq = 0.0;
  }
  const double rho = std::sqrt(rho_sq);
  double q1 = WrapToPi(std::atan2(p_LF.y(), p_LF.x()) - std::atan2(-sw, rho));
  // A foot behind the coxa axis lies under or inside the body; this branch cannot reach it.
  if (std::abs(q1) > kPi / 2) out_of_reach = true;
  q1 = Clamp(q1, lim[0], clamped);

  // Planar target in the femur plane: project the foot into the frame after Rz(q1) Tx(coxa)
  // Rx(q2). When exact this equals (u - coxa_t, w); after clamping it is the nearest point in
  // the leg plane the chain can actually sweep.
  const double c1 = std::cos(q1), s1 = std::sin(q1);
  const double x1 = c1 * p_LF.x() + s1 * p_LF.y() - leg.coxa;
  const double y1 = -s1 * p_LF.x() + c1 * p_LF.y();
  const double target_x = x1 - leg.coxa_t;
  const double target_z = -s2 * y1 + c2 * p_LF.z();

  // Wrist (tarsus joint) from the end-link angle; "down" = -z in the leg plane.
  const double cd = std::cos(orientation.delta), sd = std::sin(orientation.delta);
  const double wrist_x = target_x - leg.tarsus * cd;
  const double wrist_down = -(target_z + leg.tarsus * sd);

  // Femur/tibia two-link by the law of cosines, knee-up (q4 >= 0).
  const double f = leg.femur, t = leg.tibia;
  double c4 = (wrist_x * wrist_x + wrist_down * wrist_down - f * f - t * t) / (2.0 * f * t);
  if (c4 > 1.0 + kCosKneeSlack || c4 < -1.0 - kCosKneeSlack) out_of_reach = true;
  // Clamping c4 stretches or folds the leg towards the wrist: the nearest reachable wrist.
  c4 = std::clamp(c4, -1.0, 1.0);
  const double q4 = std::acos(c4);
  const double q3 =
      WrapToPi(std::atan2(wrist_down, wrist_x) - std::atan2(t * std::sin(q4), f + t * c4));
  const double q5 = WrapToPi(orientation.delta - q3 - q4);

  result.q << q1, q2, Clamp(q3, lim[2], clamped), Clamp(q4, lim[3], clamped),
      Clamp(q5, lim[4], clamped);
  result.status =
      out_of_reach ? IkStatus::kOutOfReach : (clamped ? IkStatus::kClamped : IkStatus::kReached);
  return result;
}

FootOrientation AlignForceEllipsoid(const model::LegGeometry& leg, const Vec3& p_LF,
                                    const Vec3& gravity_L) {
  return ForceEllipsoidAligner(leg, p_LF).Solve(gravity_L);
}

ForceEllipsoidAligner::ForceEllipsoidAligner(const model::LegGeometry& leg, const Vec3& p_LF,
                                             std::span<const Vec3> also_reach)
    : leg_(leg), p_LF_(p_LF) {
  for (const Vec3& p : also_reach) {
    if (num_also_reach_ >= kMaxAlsoReach) break;
    also_reach_[static_cast<std::size_t>(num_also_reach_++)] = p;
  }
  static_assert(kGridDelta == kAlignGridDelta && kGridBeta == kAlignGridBeta);
  // The grid's IK and force axes depend only on the foot position, not on gravity.
  const double beta_min = leg.limits[1].min, beta_max = leg.limits[1].max;
  const double step_delta = kPi / (kAlignGridDelta - 1);
  const double step_beta = (beta_max - beta_min) / (kAlignGridBeta - 1);
  for (int i = 0; i < kAlignGridDelta; ++i) {
    for (int j = 0; j < kAlignGridBeta; ++j) {
      const auto k = static_cast<std::size_t>(i * kAlignGridBeta + j);
      const FootOrientation o{i * step_delta, beta_min + j * step_beta};
      grid_valid_[k] = StrongestForceAxis(leg, p_LF, o, &grid_axis_[k]) && ReachesAll(o);
    }
  }
  result_.beta = std::clamp(0.0, beta_min, beta_max);
}

void ForceEllipsoidAligner::Start(const Vec3& gravity_L) {
  const double beta_min = leg_.limits[1].min, beta_max = leg_.limits[1].max;
  FootOrientation fallback;
  fallback.beta = std::clamp(0.0, beta_min, beta_max);
  done_ = true;
  evaluations_ = 0;
  const double g_norm = gravity_L.norm();
  if (!(g_norm > 0.0) || !std::isfinite(g_norm)) {
    result_ = fallback;
    return;
  }
  g_hat_ = gravity_L / g_norm;

  // Coarse grid: the objective has several local maxima (the smallest two singular values
  // swap), so a global look comes first. Ties keep the first point in scan order.
  const double step_delta = kPi / (kAlignGridDelta - 1);
  const double step_beta = (beta_max - beta_min) / (kAlignGridBeta - 1);
  best_ = fallback;
  best_score_ = -1.0;
  for (int i = 0; i < kAlignGridDelta; ++i) {
    for (int j = 0; j < kAlignGridBeta; ++j) {
      const auto k = static_cast<std::size_t>(i * kAlignGridBeta + j);
      const double score = grid_valid_[k] ? std::abs(grid_axis_[k].dot(g_hat_)) : -1.0;
      if (score > best_score_) {
        best_score_ = score;
        best_ = {i * step_delta, beta_min + j * step_beta};
      }
    }
  }
  if (best_score_ < 0.0) {
    result_ = fallback;
    return;
  }
  h_delta_ = step_delta / 2;
  h_beta_ = step_beta / 2;
  iteration_ = 0;
  candidate_ = 0;
  evaluations_ = 0;
  done_ = false;
}

bool ForceEllipsoidAligner::Step(int max_evaluations) {
  // Compass pattern search inside the box [0, pi] x [beta_min, beta_max]: move to the best
  // improving neighbour, halve the steps when none improves. Resumable after any evaluation.
  const double beta_min = leg_.limits[1].min, beta_max = leg_.limits[1].max;
  int evaluations = 0;
  while (!done_) {
    if (candidate_ == 0) {
      if (iteration_ >= kAlignMaxIterations ||
          (h_delta_ < kAlignMinStep && h_beta_ < kAlignMinStep)) {
        result_ = best_;
        done_ = true;
        break;
      }
      candidates_[0] = {std::min(best_.delta + h_delta_, kPi), best_.beta};
      candidates_[1] = {std::max(best_.delta - h_delta_, 0.0), best_.beta};
      candidates_[2] = {best_.delta, std::min(best_.beta + h_beta_, beta_max)};
      candidates_[3] = {best_.delta, std::max(best_.beta - h_beta_, beta_min)};
      best_k_ = -1;
      best_k_score_ = best_score_;
    }
    if (evaluations >= max_evaluations) break;
    const double score = Score(candidates_[candidate_]);
    ++evaluations;
    ++evaluations_;
    if (score > best_k_score_) {
      best_k_score_ = score;
      best_k_ = candidate_;
    }
    if (++candidate_ < 4) continue;
    candidate_ = 0;
    ++iteration_;
    if (best_k_ >= 0) {
      best_ = candidates_[best_k_];
      best_score_ = best_k_score_;
    } else {
      h_delta_ /= 2;
      h_beta_ /= 2;
    }
  }
  return done_;
}

bool ForceEllipsoidAligner::ReachesAll(const FootOrientation& o) const {
  for (int i = 0; i < num_also_reach_; ++i) {
    if (SolveLegIk(leg_, also_reach_[static_cast<std::size_t>(i)], o).status !=
        IkStatus::kReached) {
      return false;
    }
  }
  return true;
}

double ForceEllipsoidAligner::Score(const FootOrientation& o) const {
  // The extra reach checks are IK only; the score needs a Jacobian and an eigen-decomposition.
  return ReachesAll(o) ? AlignmentScore(leg_, p_LF_, o, g_hat_) : -1.0;
}

FootOrientation ForceEllipsoidAligner::Solve(const Vec3& gravity_L) {
  Start(gravity_L);
  while (!Step(kAlignMaxIterations)) {
  }
  return result_;
}

Vec5 StanceJointAngles(const model::RobotModel& model, LegId leg) {
  return SolveLegIk(model.leg_geometry(), model.p_LF_stance(leg), FootOrientation{}).q;
}

std::optional<std::array<double, kNumJoints>> SittingGoals(const model::RobotConfig& robot,
                                                           double sit_height) {
  const model::RobotModel model(robot);
  model::RobotConfig sitting = robot;
  sitting.stance.height = sit_height;
  const model::RobotModel sit_model(sitting);
  std::array<double, kNumJoints> q{};
  for (LegId leg : kAllLegs) {
    const IkResult sit =
        SolveLegIk(sit_model.leg_geometry(), sit_model.p_LF_stance(leg), FootOrientation{});
    if (sit.status != IkStatus::kReached || !WithinLimits(model.leg_geometry(), sit.q)) {
      return std::nullopt;
    }
    for (int j = 0; j < kJointsPerLeg; ++j) {
      q[static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)))] = sit.q[j];
    }
  }
  return q;
}

}  // namespace weaver::kinematics
