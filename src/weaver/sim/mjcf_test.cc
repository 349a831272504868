#include "weaver/sim/mjcf.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <random>

#include "weaver/common/angles.h"
#include "weaver/kinematics/leg_kinematics.h"
#include "weaver/sim/diagnostics.h"
#include "weaver/sim/grass.h"
#include "weaver/sim/hfield.h"
#include "weaver/sim/render.h"
#include "weaver/sim/robot_test_util.h"
#include "weaver/sim/world.h"

namespace weaver::sim {
namespace {

// MuJoCo composes poses in double precision; the XML carries 9 significant digits.
constexpr double kPoseTol = 1e-7;

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

ModelPtr Load(const std::string& xml) {
  std::string error;
  ModelPtr m(LoadMjcfString(xml, &error));
  EXPECT_NE(m, nullptr) << error;
  return m;
}

class MjcfTest : public ::testing::Test {
 protected:
  model::RobotModel robot_{model::RobotConfig{}};
  SimConfig config_;
  CameraConfig camera_;
  Terrain terrain_ = testing::MakeFlatTerrain();
};

TEST_F(MjcfTest, HasThirtyHingesAndActuatorsInJointOrder) {
  ModelPtr m = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->njnt, 31);  // free joint + 30 hinges
  EXPECT_EQ(m->nu, 30);
  EXPECT_EQ(m->nq, 7 + 30);
  int hinges = 0;
  for (int j = 0; j < m->njnt; ++j) hinges += m->jnt_type[j] == mjJNT_HINGE;
  EXPECT_EQ(hinges, 30);
  for (LegId leg : kAllLegs) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const auto joint = static_cast<JointId>(j);
      const std::string name = JointName(leg, joint);
      EXPECT_EQ(mj_name2id(m.get(), mjOBJ_ACTUATOR, name.c_str()), JointIndex(leg, joint));
      const int id = mj_name2id(m.get(), mjOBJ_JOINT, name.c_str());
      ASSERT_GE(id, 0) << name;
      const model::JointLimit& lim = robot_.leg_geometry().limits[static_cast<std::size_t>(j)];
      EXPECT_TRUE(m->jnt_limited[id]);
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * id], lim.min) << name;
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * id + 1], lim.max) << name;
      const model::ServoConfig& servo = robot_.servo(joint);
      const int dof = m->jnt_dofadr[id];
      EXPECT_DOUBLE_EQ(m->dof_armature[dof], servo.armature) << name;
      EXPECT_DOUBLE_EQ(m->dof_damping[dof], servo.viscous_friction) << name;
      EXPECT_DOUBLE_EQ(m->dof_frictionloss[dof], servo.coulomb_friction) << name;
      const int act = JointIndex(leg, joint);
      EXPECT_EQ(m->actuator_ctrllimited[act], 0) << name;  // the servo model bounds it
    }
  }
}

TEST_F(MjcfTest, TotalMassMatchesTableOne) {
  ModelPtr m = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(m, nullptr);
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, 10.3, 1e-6);  // Table 1, with battery
  EXPECT_NEAR(mass, robot_.total_mass(), 1e-9);
}

TEST_F(MjcfTest, CollisionFilterKeepsTheRobotFromTouchingItself) {
  ModelPtr m = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(m, nullptr);
  const int terrain = mj_name2id(m.get(), mjOBJ_GEOM, kTerrainHfieldName);
  ASSERT_GE(terrain, 0);
  for (int g = 0; g < m->ngeom; ++g) {
    if (g == terrain) continue;
    EXPECT_EQ(m->geom_contype[g], 2);
    EXPECT_EQ(m->geom_conaffinity[g], 1);
    EXPECT_EQ(m->geom_contype[g] & m->geom_conaffinity[g], 0);
  }
  EXPECT_EQ(m->geom_contype[terrain], 1);
  EXPECT_EQ(m->geom_conaffinity[terrain], 2);
}

// Property: the MuJoCo chain places every foot where ForwardKinematics says, for random joint
// angles within the limits and a random body pose.
TEST_F(MjcfTest, FootPositionsMatchForwardKinematics) {
  ModelPtr m = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(m, nullptr);
  mjData* d = mj_makeData(m.get());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const model::LegGeometry& g = robot_.leg_geometry();
  for (int trial = 0; trial < 20; ++trial) {
    Pose3 X_WB = Pose3::Identity();
    X_WB.translation() = Vec3(unit(rng), unit(rng), 0.3 + unit(rng));
    X_WB.linear() = FromRollPitchYaw({unit(rng) - 0.5, unit(rng) - 0.5, 6.0 * unit(rng)});
    const Eigen::Quaterniond q_WB(X_WB.linear());
    const double qroot[7] = {X_WB.translation().x(),
                             X_WB.translation().y(),
                             X_WB.translation().z(),
                             q_WB.w(),
                             q_WB.x(),
                             q_WB.y(),
                             q_WB.z()};
    for (int i = 0; i < 7; ++i) d->qpos[i] = qroot[i];
    PerLeg<Vec5> q;
    for (LegId leg : kAllLegs) {
      for (int j = 0; j < kJointsPerLeg; ++j) {
        const model::JointLimit& lim = g.limits[static_cast<std::size_t>(j)];
        q[leg][j] = lim.min + (lim.max - lim.min) * unit(rng);
        const int id =
            mj_name2id(m.get(), mjOBJ_JOINT, JointName(leg, static_cast<JointId>(j)).c_str());
        d->qpos[m->jnt_qposadr[id]] = q[leg][j];
      }
    }
    mj_kinematics(m.get(), d);
    for (LegId leg : kAllLegs) {
      const int foot = mj_name2id(m.get(), mjOBJ_GEOM, FootGeomName(leg).c_str());
      const Vec3 p_WF_mj(d->geom_xpos[3 * foot], d->geom_xpos[3 * foot + 1],
                         d->geom_xpos[3 * foot + 2]);
      const Vec3 p_WF = X_WB * (robot_.X_BL(leg) * kinematics::FootPosition(g, q[leg]));
      EXPECT_NEAR((p_WF_mj - p_WF).norm(), 0.0, kPoseTol) << kLegNames[Idx(leg)];
    }
  }
  mj_deleteData(d);
}

TEST_F(MjcfTest, StereoCamerasLookForwardAndDown) {
  camera_.mount_pitch = 0.5;
  ModelPtr m = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(m, nullptr);
  mjData* d = mj_makeData(m.get());
  // Torso at the identity orientation: B axes equal W axes.
  d->qpos[3] = 1.0;
  d->qpos[4] = d->qpos[5] = d->qpos[6] = 0.0;
  mj_kinematics(m.get(), d);
  mj_camlight(m.get(), d);
  const int left = mj_name2id(m.get(), mjOBJ_CAMERA, kLeftCameraName);
  const int right = mj_name2id(m.get(), mjOBJ_CAMERA, kRightCameraName);
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  for (int cam : {left, right}) {
    const double* R = d->cam_xmat + 9 * cam;
    // Column 2 is the camera z axis; the view direction is -z.
    const Vec3 view(-R[2], -R[5], -R[8]);
    EXPECT_NEAR((view - Vec3(std::cos(0.5), 0.0, -std::sin(0.5))).norm(), 0.0, 1e-9);
    EXPECT_NEAR(m->cam_fovy[cam], camera_.fovy * 180.0 / kPi, 1e-6);
  }
  const Vec3 baseline(d->cam_xpos[3 * left] - d->cam_xpos[3 * right],
                      d->cam_xpos[3 * left + 1] - d->cam_xpos[3 * right + 1],
                      d->cam_xpos[3 * left + 2] - d->cam_xpos[3 * right + 2]);
  EXPECT_NEAR((baseline - Vec3(0.0, camera_.baseline, 0.0)).norm(), 0.0, 1e-9);
  mj_deleteData(d);
}

// The visual model adds the grass blades and replaces the single terrain hfield by its tiles
// (hfield.h); the bodies and joints stay the physics model's.
TEST_F(MjcfTest, DecorationAddsGrassAndTilesOnlyWhenAsked) {
  const Terrain grass = testing::MakeGrassTerrain(0.2, 1.0);
  ModelPtr plain = Load(BuildWorldMjcf(robot_, config_, grass, camera_, false));
  ModelPtr decorated = Load(BuildWorldMjcf(robot_, config_, grass, camera_, true));
  ASSERT_NE(plain, nullptr);
  ASSERT_NE(decorated, nullptr);
  const int tiles = static_cast<int>(TerrainTiles(grass.hfield).size());
  EXPECT_GT(tiles, 1);
  EXPECT_GT(GrassBladeCount(grass), 0);
  EXPECT_EQ(decorated->ngeom - plain->ngeom, GrassBladeCount(grass) + tiles - 1);
  EXPECT_EQ(decorated->nhfield, tiles);
  EXPECT_EQ(plain->nhfield, 1);
  EXPECT_LT(mj_name2id(decorated.get(), mjOBJ_GEOM, kTerrainHfieldName), 0);
  EXPECT_GE(mj_name2id(plain.get(), mjOBJ_GEOM, kTerrainHfieldName), 0);
  EXPECT_EQ(decorated->nq, plain->nq);
  EXPECT_EQ(decorated->nbody, plain->nbody);
}

// sim.physics.noslip_iterations reaches MuJoCo's option (0 by default: off).
TEST_F(MjcfTest, NoSlipIterationsReachTheModel) {
  ModelPtr off = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(off, nullptr);
  EXPECT_EQ(off->opt.noslip_iterations, 0);
  config_.physics.noslip_iterations = 10;
  ModelPtr on = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(on, nullptr);
  EXPECT_EQ(on->opt.noslip_iterations, 10);
}

// sim.physics.friction_cone reaches MuJoCo's option (elliptic by default).
TEST_F(MjcfTest, FrictionConeReachesTheModel) {
  ModelPtr elliptic = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(elliptic, nullptr);
  EXPECT_EQ(elliptic->opt.cone, mjCONE_ELLIPTIC);
  config_.physics.friction_cone = FrictionCone::kPyramidal;
  ModelPtr pyramidal = Load(BuildWorldMjcf(robot_, config_, terrain_, camera_, false));
  ASSERT_NE(pyramidal, nullptr);
  EXPECT_EQ(pyramidal->opt.cone, mjCONE_PYRAMIDAL);
}

// Why the cone is elliptic: a block with mu = 0.8 on a 33 deg incline (tan 33 deg = 0.65,
// inside mu) stays put whichever way the incline faces with Coulomb's cone, but MuJoCo's
// pyramid allows only mu / sqrt(2) = 0.57 along the diagonals of the contact frame, so for
// some headings the block slides.
double SlideOnIncline(const char* cone, double heading) {
  const double slope = DegToRad(33.0);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(heading, Vec3::UnitZ()) *
                             Eigen::AngleAxisd(slope, Vec3::UnitY()));
  char xml[1024];
  std::snprintf(xml, sizeof(xml),
                "<mujoco><option timestep=\"0.002\" cone=\"%s\" solver=\"Newton\"/>"
                "<worldbody><geom type=\"plane\" size=\"5 5 0.1\" quat=\"%.9g %.9g %.9g "
                "%.9g\" friction=\"0.8 0.005 0.0001\"/><body pos=\"0 0 0.06\" quat=\"%.9g "
                "%.9g %.9g %.9g\"><freejoint/><geom type=\"box\" size=\"0.05 0.05 0.05\" "
                "mass=\"1\" friction=\"0.8 0.005 0.0001\"/></body></worldbody></mujoco>",
                cone, q.w(), q.x(), q.y(), q.z(), q.w(), q.x(), q.y(), q.z());
  ModelPtr m = Load(xml);
  if (m == nullptr) return -1.0;
  mjData* d = mj_makeData(m.get());
  for (int i = 0; i < 250; ++i) mj_step(m.get(), d);  // settle 0.5 s
  const Vec3 p0(d->qpos[0], d->qpos[1], d->qpos[2]);
  for (int i = 0; i < 500; ++i) mj_step(m.get(), d);  // then 1 s
  const double slid = (Vec3(d->qpos[0], d->qpos[1], d->qpos[2]) - p0).norm();
  mj_deleteData(d);
  return slid;
}

TEST(FrictionConeTest, OnlyThePyramidLetsABlockSlideInsideCoulombsCone) {
  double worst_elliptic = 0.0;
  double worst_pyramidal = 0.0;
  for (int k = 0; k < 8; ++k) {
    const double heading = k * kPi / 16.0;  // 0 .. 78.75 deg: the pyramid's edges and diagonals
    worst_elliptic = std::max(worst_elliptic, SlideOnIncline("elliptic", heading));
    worst_pyramidal = std::max(worst_pyramidal, SlideOnIncline("pyramidal", heading));
  }
  EXPECT_LT(worst_elliptic, 0.005);  // [m] in 1 s: soft-contact creep at most
  EXPECT_GT(worst_pyramidal, 0.05);  // [m] in 1 s: sliding
}

// FrictionUse on MuJoCo's own contact forces: a block at rest on an incline of angle a uses
// tan(a) / mu of Coulomb's cone; one on an incline steeper than atan(mu) slides with its
// contacts on the cone's edge. Returns the mean use of the block's summed contact force (its
// corner contacts share one contact frame) and its speed after 1 s [m/s].
struct BlockOnIncline {
  double use = 0.0;
  double speed = 0.0;
};
BlockOnIncline FrictionUseOnIncline(double slope_deg, double mu) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(DegToRad(slope_deg), Vec3::UnitY()));
  char xml[1024];
  std::snprintf(xml, sizeof(xml),
                "<mujoco><option timestep=\"0.002\" cone=\"elliptic\" solver=\"Newton\"/>"
                "<worldbody><geom type=\"plane\" size=\"5 5 0.1\" quat=\"%.9g %.9g %.9g "
                "%.9g\" friction=\"%.9g 0.005 0.0001\"/><body pos=\"0 0 0.06\" quat=\"%.9g "
                "%.9g %.9g %.9g\"><freejoint/><geom type=\"box\" size=\"0.05 0.05 0.05\" "
                "mass=\"1\" friction=\"%.9g 0.005 0.0001\"/></body></worldbody></mujoco>",
                q.w(), q.x(), q.y(), q.z(), mu, q.w(), q.x(), q.y(), q.z(), mu);
  ModelPtr m = Load(xml);
  BlockOnIncline out;
  if (m == nullptr) return out;
  mjData* d = mj_makeData(m.get());
  // Settle 0.5 s, then average the use over the next 0.5 s of steps with contact (a sliding
  // block hops now and then: a step without contact has no use to count).
  int counted = 0;
  for (int i = 0; i < 500; ++i) {
    mj_step(m.get(), d);
    if (i < 250 || d->ncon == 0) continue;
    double sum[3] = {0.0, 0.0, 0.0};
    for (int c = 0; c < d->ncon; ++c) {
      double f[6];
      mj_contactForce(m.get(), d, c, f);
      for (int k = 0; k < 3; ++k) sum[k] += f[k];
    }
    out.use += FrictionUse(sum, d->contact[0].friction[0]);
    ++counted;
  }
  if (counted > 0) out.use /= counted;
  out.speed = Vec3(d->qvel[0], d->qvel[1], d->qvel[2]).norm();
  mj_deleteData(d);
  return out;
}

TEST(FrictionUseTest, SlidingBlockSitsOnTheConeAndAHeldOneInsideIt) {
  const double mu = 0.8;
  for (double slope : {10.0, 20.0, 30.0}) {
    const BlockOnIncline held = FrictionUseOnIncline(slope, mu);
    EXPECT_NEAR(held.use, std::tan(DegToRad(slope)) / mu, 0.01) << slope;
    EXPECT_LT(held.speed, 0.01) << slope;  // creep at most
  }
  const BlockOnIncline sliding = FrictionUseOnIncline(42.0, mu);  // tan 42 deg = 0.90 > mu
  EXPECT_GT(sliding.speed, 0.5);
  EXPECT_GE(sliding.use, kConeEdgeUse);
  EXPECT_LT(sliding.use, 1.02);
  // No normal load or no friction: no use.
  const double none[3] = {0.0, 1.0, 0.0};
  EXPECT_EQ(FrictionUse(none, mu), 0.0);
  const double pressed[3] = {10.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(FrictionUse(pressed, 0.5), 1.0);
  EXPECT_EQ(FrictionUse(pressed, 0.0), 0.0);
}

TEST_F(MjcfTest, RejectsAnEmptyHeightfield) {
  Terrain empty;
  EXPECT_THROW(BuildWorldMjcf(robot_, config_, empty, camera_, false), std::invalid_argument);
}

}  // namespace
}  // namespace weaver::sim
