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

// The aligner of `leg` at its nominal stance foot, with the stance workspace's corners.
kinematics::ForceEllipsoidAligner MakeAligner(const model::RobotModel& model, LegId leg,
                                              const InclinationConfig& config) {
  const Pose3 X_LB = model.X_BL(leg).inverse();
  const Vec3 p_BF = model.p_BF_stance(leg);
  return kinematics::ForceEllipsoidAligner(model.leg_geometry(), X_LB * p_BF,
                                           WorkspaceCorners(X_LB, p_BF, config));
}

// The reference attitudes the law can command: |k_1 terrain angle| within both bounds.
AlignmentTableRange TableRange(const InclinationConfig& config) {
  AlignmentTableRange range;
  range.roll_max = std::min(config.max_body_tilt, config.k_r1 * config.max_terrain_angle);
  range.pitch_max = std::min(config.max_body_tilt, config.k_p1 * config.max_terrain_angle);
  range.step = config.align_table_step;
  return range;
}

}  // namespace

InclinationController::InclinationController(const InclinationConfig& config,
                                             const model::RobotModel& model)
    : config_(config), geometry_(model.leg_geometry()) {
  for (LegId leg : kAllLegs) X_BL_[leg] = model.X_BL(leg);
  if (config_.foot_orientation == FootOrientationMode::kAligned) {
    const AlignmentTableRange range = TableRange(config_);
    for (LegId leg : kAllLegs) {
      tables_[Idx(leg)] =
          AlignmentTable(MakeAligner(model, leg, config_), X_BL_[leg].linear(), range);
    }
  }
  SetTerrain({}, model.config().stance.height);
}

void InclinationController::SetTerrain(const TerrainInclination& terrain_in, double body_height) {
  InclinationInput in;
  in.terrain = terrain_in;
  in.body_height = body_height;
  ApplyLaw(in, &output_);
  for (LegId leg : kAllLegs) {
    output_.foot_orientation[leg] =
        config_.foot_orientation == FootOrientationMode::kVertical
            ? kinematics::FootOrientation{}
            : tables_[Idx(leg)].Lookup(output_.body_roll_ref, output_.body_pitch_ref);
  }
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
