#include "weaver/control/inclination_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "weaver/common/angles.h"
#include "weaver/control/stability_margin.h"

namespace weaver::control {
namespace {

constexpr double kRounding = 1e-12;

class InclinationControllerTest : public ::testing::Test {
 protected:
  model::RobotModel model_{model::RobotConfig{}};
  InclinationConfig config_;
  InclinationInput Input(const TerrainInclination& terrain) const {
    InclinationInput in;
    in.terrain = terrain;
    in.body_height = model_.config().stance.height;
    for (LegId leg : kAllLegs) in.p_BF[leg] = model_.p_BF_stance(leg);
    return in;
  }
};

// |strongest force axis . gravity| of a leg at foot position p_LF with orientation o.
double Alignment(const model::LegGeometry& g, const Vec3& p_LF,
                 const kinematics::FootOrientation& o, const Vec3& gravity_L) {
  const kinematics::IkResult ik = kinematics::SolveLegIk(g, p_LF, o);
  const kinematics::Manipulability m =
      kinematics::ComputeManipulability(kinematics::FootJacobian(g, ik.q));
  return std::abs(m.strongest_force_axis().dot(gravity_L.normalized()));
}

// Issue 12: the level-ground orientation stays reachable over the stance workspace (the foot
// +- align_reach_x along x_B, +- align_reach_z along z_B) and keeps most of the alignment of
// the unconstrained optimum at the nominal foot.
TEST_F(InclinationControllerTest, AlignedFeetReachTheWholeStanceWorkspace) {
  const InclinationController ctrl(config_, model_);
  const model::LegGeometry& g = model_.leg_geometry();
  for (LegId leg : kAllLegs) {
    const Pose3 X_LB = model_.X_BL(leg).inverse();
    const Vec3 p_BF = model_.p_BF_stance(leg);
    const Vec3 gravity_L = X_LB.linear() * Vec3(0.0, 0.0, -1.0);
    const kinematics::FootOrientation o = ctrl.output().foot_orientation[leg];
    for (double sx : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
      for (double sz : {-1.0, 0.0, 1.0}) {
        const Vec3 p =
            X_LB * (p_BF + Vec3(sx * config_.align_reach_x, 0.0, sz * config_.align_reach_z));
        EXPECT_EQ(kinematics::SolveLegIk(g, p, o).status, kinematics::IkStatus::kReached)
            << kLegNames[Idx(leg)] << " at " << sx << ", " << sz;
      }
    }
    const Vec3 p_LF = X_LB * p_BF;
    const double best =
        Alignment(g, p_LF, kinematics::AlignForceEllipsoid(g, p_LF, gravity_L), gravity_L);
    const double kept = Alignment(g, p_LF, o, gravity_L);
    const double vertical = Alignment(g, p_LF, kinematics::FootOrientation{}, gravity_L);
    std::printf("%s: alignment unconstrained %.4f, over the workspace %.4f, vertical %.4f\n",
                kLegNames[Idx(leg)], best, kept, vertical);
    EXPECT_GT(kept, vertical) << kLegNames[Idx(leg)];
    EXPECT_GE(kept, 0.9 * best) << kLegNames[Idx(leg)];
  }
}

TEST(TerrainInclinationTest, ConventionAndRoundTrip) {
  for (double a : {-0.4, 0.0, 0.3}) {
    for (double b : {-0.2, 0.0, 0.5}) {
      const TerrainInclination t = InclinationFromPlane(a, b);
      EXPECT_NEAR(PlaneSlopes(t).x(), a, kRounding);
      EXPECT_NEAR(PlaneSlopes(t).y(), b, kRounding);
      // A body with the terrain's roll and pitch has its z axis along the plane normal.
      const Vec3 z_body = FromRollPitchYaw({t.roll, t.pitch, 0.0}).col(2);
      EXPECT_LT((z_body - Vec3(-a, -b, 1.0).normalized()).norm(), kRounding);
    }
  }
  EXPECT_LT(InclinationFromPlane(0.2, 0.0).pitch, 0.0);  // uphill ahead: nose-up pitch
}

TEST_F(InclinationControllerTest, LevelTerrainGivesLevelBodyAndNoShift) {
  const InclinationController ctrl(config_, model_);
  InclinationOutput out;
  ctrl.Update(Input({}), &out);
  EXPECT_EQ(out.body_roll_ref, 0.0);
  EXPECT_EQ(out.body_pitch_ref, 0.0);
  EXPECT_EQ(out.com_shift_G.norm(), 0.0);
  EXPECT_FALSE(out.limited);
  // Same foot position and gravity in every leg frame, and a stance workspace (along x_B) that
  // is mirrored between the left and right legs: mirrored legs get the same orientation.
  const std::array<std::pair<LegId, LegId>, 3> mirrored = {
      {{LegId::kLeftFront, LegId::kRightFront},
       {LegId::kLeftMiddle, LegId::kRightMiddle},
       {LegId::kLeftRear, LegId::kRightRear}}};
  for (const auto& [a, b] : mirrored) {
    EXPECT_TRUE(std::isfinite(out.foot_orientation[a].delta));
    EXPECT_NEAR(out.foot_orientation[a].delta, out.foot_orientation[b].delta, 1e-9);
    EXPECT_NEAR(std::abs(out.foot_orientation[a].beta), std::abs(out.foot_orientation[b].beta),
                1e-9);
  }
}

TEST_F(InclinationControllerTest, BodyFollowsTerrainPartially) {
  const InclinationController ctrl(config_, model_);
  InclinationOutput out;
  ctrl.Update(Input({-0.2, 0.1}), &out);
  EXPECT_NEAR(out.body_pitch_ref, 0.35 * -0.2, kRounding);
  EXPECT_NEAR(out.body_roll_ref, 0.35 * 0.1, kRounding);
  // Steep terrain: the body reference stays within its bound.
  ctrl.Update(Input({-1.2, 1.2}), &out);
  EXPECT_LE(std::abs(out.body_pitch_ref), config_.max_body_tilt);
  EXPECT_TRUE(out.limited);
}

TEST_F(InclinationControllerTest, ShiftIsUphillWithMagnitudeK2HTanTheta) {
  const InclinationController ctrl(config_, model_);
  InclinationOutput out;
  const double theta = DegToRad(10.0);
  const double h = model_.config().stance.height;
  // Uphill towards +x_G.
  ctrl.Update(Input(InclinationFromPlane(std::tan(theta), 0.0)), &out);
  EXPECT_NEAR(out.com_shift_G.x(), 0.75 * h * std::tan(theta), kRounding);
  EXPECT_NEAR(out.com_shift_G.y(), 0.0, kRounding);
  // Uphill towards -y_G.
  ctrl.Update(Input(InclinationFromPlane(0.0, -std::tan(theta))), &out);
  EXPECT_NEAR(out.com_shift_G.y(), -0.75 * h * std::tan(theta), kRounding);
  EXPECT_NEAR(out.com_shift_G.x(), 0.0, kRounding);
}

TEST_F(InclinationControllerTest, ShiftRaisesNesmOnSlopes) {
  // Evaluated with all six feet down, the instant at which perception fits the terrain plane.
  // (During a tripod's support the margin is set by the triangle's inner edges, which a shift
  // along the slope does not widen.)
  const InclinationController ctrl(config_, model_);
  const double h = model_.config().stance.height;
  PerLeg<bool> all{};
  for (LegId leg : kAllLegs) all[leg] = true;
  for (double dir_deg = 0.0; dir_deg < 360.0; dir_deg += 22.5) {
    for (double slope_deg : {5.0, 15.0, 25.0}) {
      // A slope rising towards dir; the feet stand on it at their nominal x, y.
      const double slope = std::tan(DegToRad(slope_deg));
      const double a = slope * std::cos(DegToRad(dir_deg));
      const double b = slope * std::sin(DegToRad(dir_deg));
      PerLeg<Vec3> p_GF;
      for (LegId leg : kAllLegs) {
        const Vec3 p = model_.p_BF_stance(leg);
        p_GF[leg] = Vec3(p.x(), p.y(), a * p.x() + b * p.y());
      }
      InclinationOutput out;
      ctrl.Update(Input(InclinationFromPlane(a, b)), &out);
      // The legs keep the body height above the terrain while the CoM shifts.
      const Vec2 s = out.com_shift_G;
      const Vec3 com_before(0.0, 0.0, h);
      const Vec3 com_after(s.x(), s.y(), h + a * s.x() + b * s.y());
      const double before = ComputeNesm(p_GF, all, com_before).nesm;
      const double after = ComputeNesm(p_GF, all, com_after).nesm;
      EXPECT_GT(after, before) << "slope " << slope_deg << " deg towards " << dir_deg << " deg";
    }
  }
}

TEST_F(InclinationControllerTest, FootOrientationAlignsWithGravityInLegFrames) {
  const InclinationController ctrl(config_, model_);
  InclinationOutput level;
  InclinationOutput tilted;
  InclinationInput in = Input({});
  ctrl.Update(in, &level);
  in.body_roll = 0.2;
  in.body_pitch = -0.1;
  ctrl.Update(in, &tilted);
  // Gravity in L computed independently: rotate the world's down vector into B, then into L.
  const Vec3 down_B = (Eigen::AngleAxisd(-0.2, Vec3::UnitX()) *
                       Eigen::AngleAxisd(0.1, Vec3::UnitY()) * Vec3(0.0, 0.0, -1.0));
  for (LegId leg : kAllLegs) {
    const Vec3 g_L = model_.X_BL(leg).linear().transpose() * down_B;
    // The best alignment among the orientations that reach the stance workspace's corners.
    const Pose3 X_LB = model_.X_BL(leg).inverse();
    std::vector<Vec3> corners;
    for (double sx : {-1.0, 1.0}) {
      for (double sz : {-1.0, 1.0}) {
        corners.push_back(X_LB * (model_.p_BF_stance(leg) + Vec3(sx * config_.align_reach_x, 0.0,
                                                                 sz * config_.align_reach_z)));
      }
    }
    const kinematics::FootOrientation expected =
        kinematics::ForceEllipsoidAligner(model_.leg_geometry(), model_.p_LF_stance(leg), corners)
            .Solve(g_L);
    EXPECT_NEAR(tilted.foot_orientation[leg].delta, expected.delta, 1e-12);
    EXPECT_NEAR(tilted.foot_orientation[leg].beta, expected.beta, 1e-12);
  }
  // Front and rear legs see gravity tilt across their leg plane, so their orientation changes.
  for (LegId leg : {LegId::kLeftFront, LegId::kLeftRear, LegId::kRightRear, LegId::kRightFront}) {
    const double change =
        std::abs(tilted.foot_orientation[leg].delta - level.foot_orientation[leg].delta) +
        std::abs(tilted.foot_orientation[leg].beta - level.foot_orientation[leg].beta);
    EXPECT_GT(change, 1e-3) << kLegNames[Idx(leg)];
  }
}

TEST_F(InclinationControllerTest, TabulatedFormEqualsTheBlockingLawAtTheReferenceAttitude) {
  InclinationController ctrl(config_, model_);
  // After construction: the level-ground law; level is a table node, so the feet are exact.
  InclinationOutput level;
  ctrl.Update(Input({}), &level);
  for (LegId leg : kAllLegs) {
    EXPECT_EQ(ctrl.output().foot_orientation[leg].delta, level.foot_orientation[leg].delta);
    EXPECT_EQ(ctrl.output().foot_orientation[leg].beta, level.foot_orientation[leg].beta);
  }
  // A slope: references, CoM shift and feet at once.
  const TerrainInclination slope = InclinationFromPlane(0.25, -0.1);
  ctrl.SetTerrain(slope, model_.config().stance.height);
  InclinationInput in = Input(slope);
  InclinationOutput reference;
  ctrl.Update(in, &reference);  // references of the law
  in.body_roll = reference.body_roll_ref;
  in.body_pitch = reference.body_pitch_ref;
  ctrl.Update(in, &reference);  // gravity at the reference attitude
  EXPECT_EQ(ctrl.output().body_roll_ref, reference.body_roll_ref);
  EXPECT_EQ(ctrl.output().body_pitch_ref, reference.body_pitch_ref);
  EXPECT_EQ(ctrl.output().com_shift_G, reference.com_shift_G);
  EXPECT_TRUE(ctrl.output().R_pattern.isApprox(reference.R_pattern, kRounding));
  const Vec3 down_B = GravityInBody(reference.body_roll_ref, reference.body_pitch_ref);
  for (LegId leg : kAllLegs) {
    const kinematics::FootOrientation& o = ctrl.output().foot_orientation[leg];
    EXPECT_EQ(o.delta,
              ctrl.table(leg).Lookup(reference.body_roll_ref, reference.body_pitch_ref).delta);
    // Between nodes the table's orientation is as well aligned as the exact search's, nearly.
    const Vec3 g_L = model_.X_BL(leg).linear().transpose() * down_B;
    const Vec3 p_LF = model_.p_LF_stance(leg);
    const double exact =
        Alignment(model_.leg_geometry(), p_LF, reference.foot_orientation[leg], g_L);
    EXPECT_GT(Alignment(model_.leg_geometry(), p_LF, o, g_L), exact - 0.01) << kLegNames[Idx(leg)];
    EXPECT_NEAR(o.delta, reference.foot_orientation[leg].delta, 0.05) << kLegNames[Idx(leg)];
    EXPECT_NEAR(o.beta, reference.foot_orientation[leg].beta, 0.05) << kLegNames[Idx(leg)];
  }
}

TEST_F(InclinationControllerTest, VerticalFeetNeedNoTables) {
  config_.foot_orientation = FootOrientationMode::kVertical;
  InclinationController ctrl(config_, model_);
  ctrl.SetTerrain(InclinationFromPlane(0.3, 0.2), model_.config().stance.height);
  for (LegId leg : kAllLegs) {
    EXPECT_EQ(ctrl.table(leg).roll_nodes(), 0);
    EXPECT_EQ(ctrl.output().foot_orientation[leg].delta, kinematics::FootOrientation{}.delta);
    EXPECT_EQ(ctrl.output().foot_orientation[leg].beta, kinematics::FootOrientation{}.beta);
  }
}

TEST_F(InclinationControllerTest, PatternRotationTurnsTheTerrainIntoTheReference) {
  const InclinationController ctrl(config_, model_);
  InclinationOutput out;
  const TerrainInclination slope = InclinationFromPlane(0.2, 0.1);
  ctrl.Update(Input(slope), &out);
  const Mat3 expected = FromRollPitchYaw({out.body_roll_ref, out.body_pitch_ref, 0.0}).transpose() *
                        FromRollPitchYaw({slope.roll, slope.pitch, 0.0});
  EXPECT_TRUE(out.R_pattern.isApprox(expected, kRounding));
  ctrl.Update(Input({}), &out);
  EXPECT_TRUE(out.R_pattern.isApprox(Mat3::Identity(), kRounding));
}

}  // namespace
}  // namespace weaver::control
