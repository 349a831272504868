#include "weaver/sim/diagnostics.h"

#include <gtest/gtest.h>

#include "weaver/sim/robot_test_util.h"
#include "weaver/sim/world.h"

namespace weaver::sim {
namespace {

// Six feet held still in stance slide less than this in 1 s [m]: contact softness and the
// servos' limit cycle around their quantised goals (measured 7.5 mm).
constexpr double kStillSlipTol = 0.02;
// Femur rotation that lifts a foot clear of the ground [rad] (negative pitches the link up).
constexpr double kLift = -0.4;

class DiagnosticsTest : public ::testing::Test {
 protected:
  DiagnosticsTest() : terrain_(OneSegment()), world_(robot_, config_, terrain_, camera_, 1) {}

  /// The flat test ground as one course segment A covering x in [-1, 3] m.
  static Terrain OneSegment() {
    Terrain t = testing::MakeFlatTerrain();
    SegmentInfo a;
    a.name = "A";
    a.type = "flat";
    a.x_begin = -1.0;
    a.x_end = 3.0;
    t.segments.push_back(a);
    return t;
  }

  /// Steps the world `ticks` control ticks with the given goals and accumulator input.
  void Run(int ticks, const std::array<double, kNumJoints>& goals, const DiagnosticsInput& in,
           Diagnostics& diag) {
    for (int k = 0; k < ticks; ++k) {
      world_.SetJointGoals(goals);
      ASSERT_EQ(world_.Step(), StepStatus::kOk) << world_.failure();
      diag.Update(world_, in, world_.control_period());
    }
  }

  model::RobotModel robot_{model::RobotConfig{}};
  SimConfig config_;
  CameraConfig camera_;
  Terrain terrain_;
  World world_;
};

TEST_F(DiagnosticsTest, StandingStillIsCleanAndLosesAllNominalSpeed) {
  Diagnostics diag(terrain_);
  DiagnosticsInput in;
  for (LegId leg : kAllLegs) in.stance[leg] = true;
  in.nominal_speed = 0.1;
  // Let the robot settle on its feet first.
  Diagnostics settle(terrain_);
  Run(100, world_.standing_pose(), in, settle);
  Run(100, world_.standing_pose(), in, diag);
  const SegmentDiagnostics& t = diag.total();
  EXPECT_EQ(t.toe_strikes, 0);
  EXPECT_EQ(t.stumbles, 0);
  EXPECT_EQ(t.overload_trips, 0);
  EXPECT_LT(t.stance_slip_m, kStillSlipTol);
  EXPECT_NEAR(t.time_s, 1.0, 1e-9);
  EXPECT_NEAR(t.servo_time_s, 30.0, 1e-9);
  EXPECT_NEAR(t.nominal_distance_m, 0.1, 1e-9);
  EXPECT_NEAR(t.speed_lost(), 1.0, 0.05);
  // Standing on level ground the feet push almost straight down: far inside the cone.
  EXPECT_GT(t.friction_use(), 0.0);
  EXPECT_LT(t.friction_use(), 0.5);
  EXPECT_EQ(t.cone_edge_share(), 0.0);
  // Per joint type: the five types' squared torques make up the total, mean <= RMS <= peak,
  // and standing, the femurs carry the body while the coxae (vertical axes) carry almost nothing.
  double sq = 0.0;
  for (int j = 0; j < kJointsPerLeg; ++j) {
    sq += t.torque_sq_s_by_type[static_cast<std::size_t>(j)];
    EXPECT_LE(t.torque_mean_of_type(j), t.torque_rms_of_type(j) + 1e-12) << j;
    EXPECT_LE(t.torque_rms_of_type(j), t.torque_peak_by_type[static_cast<std::size_t>(j)]) << j;
  }
  EXPECT_NEAR(sq, t.torque_sq_s, 1e-9 * t.torque_sq_s);
  const int femur = static_cast<int>(JointId::kFemur), coxa = static_cast<int>(JointId::kCoxa);
  EXPECT_GT(t.torque_rms_of_type(femur), 3.0 * t.torque_rms_of_type(coxa));
}

TEST_F(DiagnosticsTest, CountsAnEarlySwingContactAndALostStanceFoot) {
  Diagnostics diag(terrain_);
  DiagnosticsInput in;
  for (LegId leg : kAllLegs) in.stance[leg] = true;
  in.f_stride = 0.5;  // stance and swing 1 s each
  Run(50, world_.standing_pose(), in, diag);
  // LM starts a swing, lifts for 0.2 s and comes straight down again: a contact 0.3-0.5 s into
  // a 1 s swing is a toe strike.
  std::array<double, kNumJoints> goals = world_.standing_pose();
  const auto lm = static_cast<std::size_t>(JointIndex(LegId::kLeftMiddle, JointId::kFemur));
  goals[lm] += kLift;
  in.stance[LegId::kLeftMiddle] = false;
  Run(20, goals, in, diag);
  EXPECT_FALSE(world_.foot_contacts()[LegId::kLeftMiddle].in_contact);
  Run(30, world_.standing_pose(), in, diag);
  EXPECT_TRUE(world_.foot_contacts()[LegId::kLeftMiddle].in_contact);
  EXPECT_EQ(diag.total().toe_strikes, 1);
  EXPECT_EQ(diag.total().stumbles, 0);
  // RM, in stance for 1 s already, loses its ground: a stumble, counted once.
  goals = world_.standing_pose();
  const auto rm = static_cast<std::size_t>(JointIndex(LegId::kRightMiddle, JointId::kFemur));
  goals[rm] += kLift;
  Run(60, goals, in, diag);
  EXPECT_FALSE(world_.foot_contacts()[LegId::kRightMiddle].in_contact);
  EXPECT_EQ(diag.total().stumbles, 1);
  EXPECT_EQ(diag.total().toe_strikes, 1);
  // The course is one segment: it holds every count.
  ASSERT_EQ(diag.segments().size(), 1u);
  EXPECT_EQ(diag.segments()[0].stumbles, 1);
}

TEST_F(DiagnosticsTest, SplitsContactOutOfScheduleByHalfOfThePhase) {
  DiagnosticsInput in;
  for (LegId leg : kAllLegs) in.stance[leg] = true;
  in.f_stride = 0.5;  // stance and swing 1 s each
  // Let the robot settle on its feet first (it is spawned above the ground).
  Diagnostics settle(terrain_);
  Run(100, world_.standing_pose(), in, settle);
  Diagnostics diag(terrain_);
  Run(50, world_.standing_pose(), in, diag);
  const SegmentDiagnostics settled = diag.total();
  EXPECT_NEAR(settled.stance_phase_s, 6 * 0.5, 1e-9);
  EXPECT_EQ(settled.swing_phase_s, 0.0);
  EXPECT_LT(settled.late_touchdown_s + settled.early_liftoff_s, 0.02);
  // LM is scheduled to swing for 1 s but its foot stays on the ground the whole time: half a
  // second of late lift-off, then half a second of early touchdown.
  in.stance[LegId::kLeftMiddle] = false;
  Run(100, world_.standing_pose(), in, diag);
  const SegmentDiagnostics& t = diag.total();
  EXPECT_NEAR(t.swing_phase_s, 1.0, 1e-9);
  EXPECT_NEAR(t.late_liftoff_s, 0.5, 0.011);
  EXPECT_NEAR(t.early_touchdown_s, 0.5, 0.011);
  EXPECT_NEAR(t.swing_share(t.late_liftoff_s) + t.swing_share(t.early_touchdown_s), 1.0, 1e-9);
  // Back in stance with the foot held up for 1 s: late touchdown, then early lift-off.
  in.stance[LegId::kLeftMiddle] = true;
  std::array<double, kNumJoints> goals = world_.standing_pose();
  goals[static_cast<std::size_t>(JointIndex(LegId::kLeftMiddle, JointId::kFemur))] += kLift;
  Run(100, goals, in, diag);
  EXPECT_NEAR(t.late_touchdown_s - settled.late_touchdown_s, 0.5, 0.1);  // the lift takes ticks
  EXPECT_NEAR(t.early_liftoff_s - settled.early_liftoff_s, 0.5, 0.011);
  EXPECT_NEAR(t.late_liftoff_s, 0.5, 0.011);  // the swing figures are untouched
}

}  // namespace
}  // namespace weaver::sim
