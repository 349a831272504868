#include "weaver/estimation/leg_state.h"

#include "weaver/common/check.h"
#include "weaver/kinematics/leg_kinematics.h"

namespace weaver::estimation {

Vec3 GroundForceOnFoot(const Mat65& J_L, const Vec5& tau) {
  // The servos balance the ground's force on the foot: tau = -J_v^T F.
  return -kinematics::FootForceFromTorques(J_L, tau);
}

Vec5 LegJoints(const std::array<double, kNumJoints>& values, LegId leg) {
  Vec5 out;
  for (int j = 0; j < kJointsPerLeg; ++j) {
    out[j] = values[static_cast<std::size_t>(JointIndex(leg, static_cast<JointId>(j)))];
  }
  return out;
}

void ComputeLegStates(const model::RobotModel& model, const std::array<double, kNumJoints>& q,
                      const std::array<double, kNumJoints>& tau, PerLeg<LegState>* out) {
  WEAVER_CHECK(out != nullptr);
  const model::LegGeometry& geometry = model.leg_geometry();
  for (LegId leg : kAllLegs) {
    LegState& s = (*out)[leg];
    s.q = LegJoints(q, leg);
    s.tau = LegJoints(tau, leg);
    s.J_L = kinematics::FootJacobian(geometry, s.q, &s.p_LF);
    s.F_L = GroundForceOnFoot(s.J_L, s.tau);
    const Pose3& X_BL = model.X_BL(leg);
    s.p_BF = X_BL * s.p_LF;
    s.F_B = X_BL.linear() * s.F_L;
  }
}

}  // namespace weaver::estimation
