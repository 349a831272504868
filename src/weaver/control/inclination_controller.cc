#include "weaver/control/inclination_controller.h"

#include <algorithm>
#include <cmath>

#include "weaver/common/angles.h"
#include "weaver/common/check.h"

namespace weaver::control {
namespace {

// Clamps `value` to +-bound and records whether it was limited.
double Bound(double value, double bound, bool* limited) {
  const double v = std::clamp(value, -bound, bound);
  *limited = *limited || v != value;
  return v;
}

}  // namespace

TerrainInclination InclinationFromPlane(double a, double b) {
  TerrainInclination t;
  t.pitch = -std::atan(a);
  t.roll = std::atan(b * std::cos(t.pitch));
  return t;
}

Vec2 PlaneSlopes(const TerrainInclination& terrain) {
  return Vec2(-std::tan(terrain.pitch), std::tan(terrain.roll) / std::cos(terrain.pitch));
}

namespace {

// One aligner per leg at the nominal stance foot, p_LF = X_BL^-1 p_BF_stance, whose result
// must also reach the corners of the stance workspace: the foot +- align_reach_x along x_B
// (the stroke) and +- align_reach_z along z_B (impedance and attitude), in L.
std::array<Vec3, 4> WorkspaceCorners(const Pose3& X_LB, const Vec3& p_BF,
                                     const InclinationConfig& config) {
  std::array<Vec3, 4> corners;
  std::size_t n = 0;
  for (double sx : {-1.0, 1.0}) {
    for (double sz : {-1.0, 1.0}) {
      corners[n++] =
          X_LB * (p_BF + Vec3(sx * config.align_reach_x, 0.0, sz * config.align_reach_z));
    }
  }
  return corners;
}

std::array<kinematics::ForceEllipsoidAligner, kNumLegs> MakeAligners(
    const model::RobotModel& model, const InclinationConfig& config) {
  auto make = [&](int i) {
    const LegId leg = kAllLegs[static_cast<std::size_t>(i)];
    const Pose3 X_LB = model.X_BL(leg).inverse();
    const Vec3 p_BF = model.p_BF_stance(leg);
    return kinematics::ForceEllipsoidAligner(model.leg_geometry(), X_LB * p_BF,
                                             WorkspaceCorners(X_LB, p_BF, config));
  };
  return {make(0), make(1), make(2), make(3), make(4), make(5)};
}

// Gravity direction in B for a body at roll and pitch (non-finite angles count as level).
Vec3 GravityInBody(double roll, double pitch) {
  const Mat3 R_GB =
      FromRollPitchYaw({std::isfinite(roll) ? roll : 0.0, std::isfinite(pitch) ? pitch : 0.0, 0.0});
  return R_GB.transpose() * Vec3(0.0, 0.0, -1.0);
}

}  // namespace

InclinationController::InclinationController(const InclinationConfig& config,
                                             const model::RobotModel& model)
    : config_(config), geometry_(model.leg_geometry()), aligners_(MakeAligners(model, config)) {
  for (LegId leg : kAllLegs) X_BL_[leg] = model.X_BL(leg);
  SetTerrain({}, model.config().stance.height);
  while (!Step(1 << 20)) {
  }
}

void InclinationController::SetTerrain(const TerrainInclination& terrain_in, double body_height) {
  InclinationInput in;
  in.terrain = terrain_in;
  in.body_height = body_height;
  const PerLeg<kinematics::FootOrientation> feet = output_.foot_orientation;
  ApplyLaw(in, &output_);
  output_.foot_orientation = feet;  // each leg's changes when its search finishes
  const Vec3 gravity_B = GravityInBody(output_.body_roll_ref, output_.body_pitch_ref);
  for (LegId leg : kAllLegs) {
    aligners_[Idx(leg)].Start(X_BL_[leg].linear().transpose() * gravity_B);
  }
  next_leg_ = 0;
}

bool InclinationController::Step(int max_evaluations) {
  if (config_.foot_orientation == FootOrientationMode::kVertical) {
    for (LegId leg : kAllLegs) output_.foot_orientation[leg] = kinematics::FootOrientation{};
    next_leg_ = kNumLegs;
    return true;
  }
  int budget = std::max(1, max_evaluations);
  while (next_leg_ < kNumLegs && budget > 0) {
    kinematics::ForceEllipsoidAligner& aligner = aligners_[static_cast<std::size_t>(next_leg_)];
    const int before = aligner.evaluations();
    const bool finished = aligner.Step(budget);
    budget -= aligner.evaluations() - before;
    if (!finished) break;
    output_.foot_orientation[kAllLegs[static_cast<std::size_t>(next_leg_)]] = aligner.result();
    ++next_leg_;
  }
  return aligned();
}

void InclinationController::ApplyLaw(const InclinationInput& input, InclinationOutput* out) const {
  bool limited = false;
  // Non-finite terrain angles count as level terrain.
  TerrainInclination terrain = input.terrain;
  if (!std::isfinite(terrain.pitch) || !std::isfinite(terrain.roll)) {
    terrain = {};
    limited = true;
  }
  const TerrainInclination unclamped = terrain;
  terrain.pitch = Bound(terrain.pitch, config_.max_terrain_angle, &limited);
  terrain.roll = Bound(terrain.roll, config_.max_terrain_angle, &limited);

  // The body partially follows the terrain.
  out->body_roll_ref = Bound(config_.k_r1 * terrain.roll, config_.max_body_tilt, &limited);
  out->body_pitch_ref = Bound(config_.k_p1 * terrain.pitch, config_.max_body_tilt, &limited);

  // Uphill CoM shift, a fraction of the offset h tan(theta) per horizontal axis of G.
  const Vec2 slopes = PlaneSlopes(terrain);
  const double h = std::isfinite(input.body_height) ? std::max(0.0, input.body_height) : 0.0;
  out->com_shift_G = Vec2(Bound(config_.k_p2 * h * slopes.x(), config_.max_com_shift, &limited),
                          Bound(config_.k_r2 * h * slopes.y(), config_.max_com_shift, &limited));

  // The stance pattern turns from the terrain plane to the reference attitude.
  const Mat3 R_terrain = FromRollPitchYaw({unclamped.roll, unclamped.pitch, 0.0});
  const Mat3 R_target = FromRollPitchYaw({out->body_roll_ref, out->body_pitch_ref, 0.0});
  out->R_pattern = R_target.transpose() * R_terrain;
  out->limited = limited;
}

void InclinationController::Update(const InclinationInput& input, InclinationOutput* out) const {
  WEAVER_CHECK(out != nullptr);
  ApplyLaw(input, out);
  // Gravity in each leg frame from the given attitude; align the force ellipsoids with it.
  const Vec3 gravity_B = GravityInBody(input.body_roll, input.body_pitch);
  for (LegId leg : kAllLegs) {
    const Vec3 gravity_L = X_BL_[leg].linear().transpose() * gravity_B;
    const Pose3 X_LB = X_BL_[leg].inverse();
    out->foot_orientation[leg] =
        config_.foot_orientation == FootOrientationMode::kVertical
            ? kinematics::FootOrientation{}
            : kinematics::ForceEllipsoidAligner(geometry_, X_LB * input.p_BF[leg],
                                                WorkspaceCorners(X_LB, input.p_BF[leg], config_))
                  .Solve(gravity_L);
  }
}

}  // namespace weaver::control
