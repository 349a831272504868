#include "weaver/sim/stone_sleep.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <string>

#include "weaver/sim/mjcf.h"
#include "weaver/sim/robot_test_util.h"
#include "weaver/sim/world.h"

namespace weaver::sim {
namespace {

// A plane, a "robot" (a free sphere, the subtree StoneSleep treats as the robot) and two
// ellipsoid stones, with the contact bits of the generated world (ground 1/2, robot 2/1,
// stones 3/3). Stone A rests at x = 0, stone B at x = xb; the robot starts at x = xr.
std::string Scene(double xb, double xr) {
  char buf[2048];
  std::snprintf(buf, sizeof(buf),
                "<mujoco><option timestep=\"0.002\" cone=\"elliptic\"/><worldbody>"
                "<geom name=\"ground\" type=\"plane\" size=\"5 5 0.1\" contype=\"1\" "
                "conaffinity=\"2\" friction=\"0.8 0.005 0.0001\"/>"
                "<body name=\"stone_a\" pos=\"0 0 0.0199\"><freejoint/><geom type=\"ellipsoid\" "
                "size=\"0.04 0.03 0.02\" mass=\"0.2\" contype=\"3\" conaffinity=\"3\"/></body>"
                "<body name=\"stone_b\" pos=\"%.6g 0 0.0199\"><freejoint/><geom type=\"ellipsoid\" "
                "size=\"0.04 0.03 0.02\" mass=\"0.2\" contype=\"3\" conaffinity=\"3\"/></body>"
                "<body name=\"robot\" pos=\"%.6g 0 0.02\"><freejoint/><geom type=\"sphere\" "
                "size=\"0.02\" mass=\"1\" contype=\"2\" conaffinity=\"1\"/></body>"
                "</worldbody></mujoco>",
                xb, xr);
  return buf;
}

// How far a woken stone that nothing touches may move in 0.5 s [m]: its resting contacts come
// back at the equilibrium it slept in, so only the plane's creep remains (measured < 1e-7).
constexpr double kWakeJump = 1e-6;

// Steps of one control period (10 ms at 2 ms steps), as World::Step runs them.
constexpr int kSubsteps = 5;
constexpr double kPeriod = 0.01;

class StoneSleepTest : public ::testing::Test {
 protected:
  void Load(double xb, double xr, const StoneSleepConfig& config = StoneSleepConfig{}) {
    std::string error;
    m_ = LoadMjcfString(Scene(xb, xr), &error);
    ASSERT_NE(m_, nullptr) << error;
    d_ = mj_makeData(m_);
    mj_forward(m_, d_);
    robot_ = mj_name2id(m_, mjOBJ_BODY, "robot");
    sleep_ = std::make_unique<StoneSleep>(m_, robot_, config);
  }
  void TearDown() override {
    if (d_ != nullptr) mj_deleteData(d_);
    if (m_ != nullptr) mj_deleteModel(m_);
  }
  // One control period as World::Step runs it: the sleeping rule, then the physics steps with
  // the sleeping stones held.
  void Period() {
    sleep_->Update(m_, d_, kPeriod);
    for (int s = 0; s < kSubsteps; ++s) {
      sleep_->HoldSleeping(d_);
      mj_step(m_, d_);
    }
  }
  void Run(double seconds) {
    for (int k = 0; k < std::lround(seconds / kPeriod); ++k) Period();
  }
  std::array<double, 7> Pose(int k) const {
    std::array<double, 7> q{};
    const int j = m_->body_jntadr[sleep_->body(k)];
    for (int i = 0; i < 7; ++i) q[static_cast<std::size_t>(i)] = d_->qpos[m_->jnt_qposadr[j] + i];
    return q;
  }
  // Contacts in which the stone called `name` takes part.
  int ContactsOf(const char* name) const {
    const int g = m_->body_geomadr[mj_name2id(m_, mjOBJ_BODY, name)];
    int n = 0;
    for (int c = 0; c < d_->ncon; ++c) n += d_->contact[c].geom1 == g || d_->contact[c].geom2 == g;
    return n;
  }
  void PushRobotTowardsA(double speed) {
    const int dof = m_->jnt_dofadr[m_->body_jntadr[robot_]];
    d_->qvel[dof] = speed;
  }

  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int robot_ = -1;
  std::unique_ptr<StoneSleep> sleep_;
};

TEST_F(StoneSleepTest, FindsTheStonesAndNotTheRobot) {
  Load(1.0, 3.0);
  EXPECT_EQ(sleep_->counters().stones, 2);
  EXPECT_EQ(std::string(mj_id2name(m_, mjOBJ_BODY, sleep_->body(0))), "stone_a");
  EXPECT_EQ(std::string(mj_id2name(m_, mjOBJ_BODY, sleep_->body(1))), "stone_b");
}

TEST_F(StoneSleepTest, AStoneAtRestFarFromEverythingSleepsAndKeepsItsPoseExactly) {
  Load(1.0, 3.0);
  Run(0.3);  // settling: not yet rested `time`
  EXPECT_FALSE(sleep_->asleep(0));
  EXPECT_GT(ContactsOf("stone_a"), 0);
  Run(1.0);
  ASSERT_TRUE(sleep_->asleep(0));
  ASSERT_TRUE(sleep_->asleep(1));
  const std::array<double, 7> held = Pose(0);
  Run(2.0);
  EXPECT_EQ(Pose(0), held);  // bit for bit: weight carried, velocity zero, pose rewritten
  EXPECT_EQ(ContactsOf("stone_a"), 0);
  EXPECT_EQ(sleep_->counters().asleep, 2);
  EXPECT_EQ(sleep_->counters().sleeps, 2u);
  EXPECT_GT(sleep_->counters().asleep_stone_s, 2 * 2.0 - 1e-9);
}

TEST_F(StoneSleepTest, AStoneNearTheRobotStaysAwake) {
  // The robot's sphere (r 0.02) rests 0.1 m from stone A (r 0.04): within the bounding radii
  // plus the 0.05 m margin.
  Load(1.0, 0.1);
  Run(2.0);
  EXPECT_FALSE(sleep_->asleep(0));
  EXPECT_TRUE(sleep_->asleep(1));
}

TEST_F(StoneSleepTest, TheRobotComingNearWakesTheStoneBeforeItTouchesIt) {
  Load(1.0, 0.4);
  Run(1.5);
  ASSERT_TRUE(sleep_->asleep(0));
  const double z_rest = Pose(0)[2];
  // Roll the robot's sphere into stone A at 0.8 m/s: it wakes before the contact and is pushed.
  PushRobotTowardsA(-0.8);
  bool woke_before_contact = false;
  for (int k = 0; k < 150; ++k) {
    Period();
    if (!sleep_->asleep(0) && !woke_before_contact) {
      // No robot contact with the stone yet when it wakes.
      const int g = m_->body_geomadr[sleep_->body(0)];
      const int r = m_->body_geomadr[robot_];
      bool touching = false;
      for (int c = 0; c < d_->ncon; ++c) {
        const mjContact& con = d_->contact[c];
        touching |= (con.geom1 == g && con.geom2 == r) || (con.geom1 == r && con.geom2 == g);
      }
      EXPECT_FALSE(touching);
      woke_before_contact = true;
    }
  }
  EXPECT_TRUE(woke_before_contact);
  EXPECT_GE(sleep_->counters().wakes, 1u);
  // It stood on the ground again (its resting contacts came back) and was pushed away.
  EXPECT_NEAR(Pose(0)[2], z_rest, 0.01);
  EXPECT_LT(Pose(0)[0], -0.02);
}

TEST_F(StoneSleepTest, AWokenStoneThatNothingTouchesStaysWhereItSlept) {
  Load(1.0, 3.0);
  Run(1.5);
  ASSERT_TRUE(sleep_->asleep(0));
  const std::array<double, 7> held = Pose(0);
  // The robot comes near (0.04 m gap, no contact): A wakes and its resting contacts return from
  // the pose it slept in, without a jump.
  const int rq = m_->jnt_qposadr[m_->body_jntadr[robot_]];
  d_->qpos[rq] = 0.1;
  mj_forward(m_, d_);
  Run(0.5);
  ASSERT_FALSE(sleep_->asleep(0));
  EXPECT_GT(ContactsOf("stone_a"), 0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(Pose(0)[static_cast<std::size_t>(i)], held[static_cast<std::size_t>(i)], kWakeJump)
        << "axis " << i;
  }
}

TEST_F(StoneSleepTest, AMovingStoneWakesTheSleepingStoneItRunsInto) {
  Load(0.25, 3.0);
  Run(1.5);
  ASSERT_TRUE(sleep_->asleep(0));
  ASSERT_TRUE(sleep_->asleep(1));
  // The robot comes near B (B wakes) and leaves; B is sent sliding into A at 2.2 m/s (it stops
  // 0.25 m further on friction 1 alone, A is 0.17 m away): A wakes and is hit, not passed.
  const int rq = m_->jnt_qposadr[m_->body_jntadr[robot_]];
  d_->qpos[rq] = 0.33;
  mj_forward(m_, d_);  // as World::SetBodyPose does
  Period();
  ASSERT_FALSE(sleep_->asleep(1));
  ASSERT_TRUE(sleep_->asleep(0));
  d_->qpos[rq] = 3.0;
  mj_forward(m_, d_);
  d_->qvel[m_->jnt_dofadr[m_->body_jntadr[sleep_->body(1)]]] = -2.2;
  Run(0.5);
  EXPECT_EQ(sleep_->counters().wakes, 2u);
  EXPECT_LT(Pose(0)[0], -0.005);             // A was pushed by B
  EXPECT_GT(Pose(1)[0] - Pose(0)[0], 0.05);  // and B stopped at it (semi-axes 0.03-0.04 m)
}

TEST_F(StoneSleepTest, SleepingBreaksNoPileAndTouchingStonesSleepTogether) {
  // B rests against A (0.08 m apart along x, both 0.04 m semi-axes): one group.
  Load(0.081, 3.0);
  for (int k = 0; k < 200; ++k) {
    Period();
    EXPECT_EQ(sleep_->asleep(0), sleep_->asleep(1)) << "period " << k;
  }
  EXPECT_TRUE(sleep_->asleep(0));
}

TEST_F(StoneSleepTest, DisabledItLeavesEveryStoneAwake) {
  StoneSleepConfig off;
  off.enabled = false;
  Load(1.0, 3.0, off);
  Run(1.5);
  EXPECT_EQ(sleep_->counters().stones, 0);
  EXPECT_GT(ContactsOf("stone_a"), 0);
}

TEST(WorldStoneSleep, StonesFarFromTheStandingRobotSleepAndCostNoContacts) {
  const model::RobotModel robot{model::RobotConfig{}};
  SimConfig config;
  Terrain terrain = testing::MakeFlatTerrain();
  // Two stones 2 m ahead of the robot (it stands at x = 0.5).
  terrain.stones.push_back(Stone{Vec3(2.5, 0.2, 0.021), 0.3, Vec3(0.04, 0.03, 0.02), 0.2, 0.8});
  terrain.stones.push_back(Stone{Vec3(2.5, -0.2, 0.021), 1.1, Vec3(0.03, 0.03, 0.02), 0.15, 0.8});
  World world(robot, config, terrain, CameraConfig{}, 1);
  World awake_world(
      robot,
      [&] {
        SimConfig c = config;
        c.physics.stone_sleep.enabled = false;
        return c;
      }(),
      terrain, CameraConfig{}, 1);
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(world.Step(), StepStatus::kOk) << world.failure();
    ASSERT_EQ(awake_world.Step(), StepStatus::kOk) << awake_world.failure();
  }
  EXPECT_EQ(world.stone_sleep().counters().asleep, 2);
  EXPECT_LT(world.data()->ncon, awake_world.data()->ncon);
  // The robot does the same with its stones asleep: they never touched it.
  EXPECT_NEAR(world.X_WB().translation().z(), awake_world.X_WB().translation().z(), 1e-6);
}

}  // namespace
}  // namespace weaver::sim
