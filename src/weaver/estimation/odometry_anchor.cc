#include "weaver/estimation/odometry_anchor.h"

#include <algorithm>
#include <cmath>

#include "weaver/common/angles.h"

namespace weaver::estimation {
namespace {

Vec3 RotateZ(double yaw, const Vec3& p) {
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()};
}

bool Finite(const PoseEstimate& p) {
  return p.p_WB.allFinite() && std::isfinite(p.yaw) && std::isfinite(p.roll) &&
         std::isfinite(p.pitch);
}

}  // namespace

PoseEstimate ApplyCorrection(const PlanarCorrection& c, const PoseEstimate& base) {
  PoseEstimate fused = base;
  fused.p_WB = RotateZ(c.dyaw, base.p_WB) + c.d;
  fused.yaw = WrapToPi(base.yaw + c.dyaw);
  return fused;
}

PlanarCorrection CorrectionBetween(const PoseEstimate& base, const PoseEstimate& fused) {
  PlanarCorrection c;
  c.dyaw = WrapToPi(fused.yaw - base.yaw);
  c.d = fused.p_WB - RotateZ(c.dyaw, base.p_WB);
  return c;
}

void OdometryAnchor::Reset() {
  current_ = PlanarCorrection{};
  target_ = PlanarCorrection{};
  link_ = PlanarCorrection{};
  linked_ = false;
  relink_ = false;
}

bool OdometryAnchor::Correct(const PoseEstimate& base_at_fix, const PoseEstimate& fix) {
  if (!fix.valid || !base_at_fix.valid || !Finite(fix) || !Finite(base_at_fix)) return false;
  if (relink_) {
    link_ = CorrectionBetween(fix, ApplyCorrection(target_, base_at_fix));
    linked_ = true;
    relink_ = false;
  }
  // Unlinked, the fix is taken as it is (not through an identity link: WrapToPi rounds).
  target_ = CorrectionBetween(base_at_fix, linked_ ? ApplyCorrection(link_, fix) : fix);
  return true;
}

Vec3 OdometryAnchor::FixToBase(const Vec3& v) const {
  // fused = Rz(target.dyaw) base + target.d, and a fix f stands for Rz(link.dyaw) f + link.d.
  return RotateZ((linked_ ? link_.dyaw : 0.0) - target_.dyaw, v);
}

PoseEstimate OdometryAnchor::Apply(const PoseEstimate& base, double dt) {
  // Glide in the fused pose of this tick, not in (d, dyaw): a yaw change of the correction
  // rotates about the world origin, and blending it there would swing the pose far from it.
  const PoseEstimate now = ApplyCorrection(current_, base);
  const PoseEstimate goal = ApplyCorrection(target_, base);
  const double a = std::clamp(dt / correction_time_, 0.0, 1.0);
  PoseEstimate next = now;
  next.p_WB = now.p_WB + a * (goal.p_WB - now.p_WB);
  next.yaw = WrapToPi(now.yaw + a * WrapToPi(goal.yaw - now.yaw));
  if (!Finite(next)) return now;
  current_ = CorrectionBetween(base, next);
  return next;
}

}  // namespace weaver::estimation
