#include "weaver/experiments/aggregate.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace weaver::experiments {
namespace {

RunSummary MakeRun(const std::string& mode, int seed, double cot, double var_roll,
                   RunOutcome outcome = RunOutcome::kFinished) {
  RunSummary s;
  s.scenario = "testbed";
  s.mode = mode;
  s.seed = seed;
  s.outcome = outcome;
  s.cot_mean = cot;
  SegmentMetrics a;
  a.name = "A";
  a.visited = true;
  a.cot_mean = cot;
  a.var_roll = var_roll;
  a.var_pitch = 2 * var_roll;
  s.segments.push_back(a);
  return s;
}

TEST(AggregateTest, ReductionsAgainstBaselineFollowEquation24) {
  std::vector<RunRecord> runs = {
      {"non-adaptive", 1, "d1", MakeRun("non-adaptive", 1, 50.0, 0.004), ""},
      {"non-adaptive", 2, "d2", MakeRun("non-adaptive", 2, 54.0, 0.004), ""},
      {"exteroceptive", 1, "d3", MakeRun("exteroceptive", 1, 36.0, 0.001), ""},
      {"exteroceptive", 2, "d4", MakeRun("exteroceptive", 2, 37.0, 0.003), ""},
  };
  const auto j = nlohmann::json::parse(
      AggregateExperiment("testbed", 2, "non-adaptive", {"non-adaptive", "exteroceptive"}, runs));
  EXPECT_DOUBLE_EQ(j["sets"]["non-adaptive"]["cot_mean"].get<double>(), 52.0);
  EXPECT_NEAR(j["sets"]["non-adaptive"]["cot_std"].get<double>(), std::sqrt(8.0), 1e-12);
  EXPECT_NEAR(j["reductions"]["exteroceptive"]["cot_pct"].get<double>(),
              100.0 * (1.0 - 36.5 / 52.0), 1e-9);
  // S per run against the baseline mean variance 0.004: 75 % and 25 %, mean 50 %.
  EXPECT_NEAR(j["reductions"]["exteroceptive"]["segments"]["A"]["s_roll"].get<double>(), 50.0,
              1e-9);
  EXPECT_NEAR(j["reductions"]["exteroceptive"]["segments"]["A"]["s_pitch"].get<double>(), 50.0,
              1e-9);
  EXPECT_FALSE(j["reductions"].contains("non-adaptive"));
}

TEST(AggregateTest, FailedFallenAndShortRunsAreListedButNotAveraged) {
  std::vector<RunRecord> runs = {
      {"combined", 1, "d1", MakeRun("combined", 1, 40.0, 0.002), ""},
      {"combined", 2, "d2", MakeRun("combined", 2, 90.0, 0.02, RunOutcome::kFell), ""},
      {"combined", 3, "d3", std::nullopt, "run crashed (signal 11)"},
      {"combined", 4, "d4", MakeRun("combined", 4, 70.0, 0.002, RunOutcome::kShortOfGoal), ""},
  };
  const auto j =
      nlohmann::json::parse(AggregateExperiment("grass", 4, "exteroceptive", {"combined"}, runs));
  EXPECT_DOUBLE_EQ(j["sets"]["combined"]["cot_mean"].get<double>(), 40.0);
  EXPECT_EQ(j["sets"]["combined"]["finished"].get<int>(), 1);
  EXPECT_EQ(j["sets"]["combined"]["fell"].get<int>(), 1);
  EXPECT_EQ(j["sets"]["combined"]["failed"].get<int>(), 1);
  EXPECT_EQ(j["sets"]["combined"]["short_of_goal"].get<int>(), 1);
  ASSERT_EQ(j["run_list"].size(), 4u);
  EXPECT_EQ(j["run_list"][2]["outcome"], "failed");
  EXPECT_EQ(j["run_list"][2]["message"], "run crashed (signal 11)");
  EXPECT_EQ(j["run_list"][3]["outcome"], "short_of_goal");
}

// The simulator's pose judges a finish the controller declared on its estimate: inside the
// path follower's circle of acceptance it stands, outside it is short of the goal; the name
// round-trips through summary.json.
TEST(RunOutcomeTest, AFinishOutsideTheCircleOfAcceptanceIsShortOfTheGoal) {
  const Vec2 goal(8.6, 0.0);
  EXPECT_EQ(JudgeFinish(Vec2(8.6, 0.3), goal, 1.0), RunOutcome::kFinished);
  EXPECT_EQ(JudgeFinish(Vec2(7.7, 0.0), goal, 1.0), RunOutcome::kFinished);
  EXPECT_EQ(JudgeFinish(Vec2(7.5, 0.0), goal, 1.0), RunOutcome::kShortOfGoal);
  EXPECT_EQ(JudgeFinish(Vec2(8.6, -1.2), goal, 1.0), RunOutcome::kShortOfGoal);
  const RunSummary s = MakeRun("non-adaptive", 2, 66.9, 0.002, RunOutcome::kShortOfGoal);
  const RunSummary back = RunSummaryFromJson(ToJson(s));
  EXPECT_EQ(back.outcome, RunOutcome::kShortOfGoal);
  EXPECT_FALSE(back.finished());
  EXPECT_STREQ(OutcomeName(back.outcome), "short_of_goal");
}

TEST(AggregateTest, SummaryJsonRoundTrip) {
  RunSummary s = MakeRun("proprioceptive", 7, 43.0, 0.001, RunOutcome::kFell);
  s.message = "tilt 1.2 rad > 0.8 rad";
  s.faults = {{"ik_clamped", 3}};
  s.approximations = {"odometry: ground-truth pose"};
  const RunSummary back = RunSummaryFromJson(ToJson(s));
  EXPECT_EQ(back.mode, "proprioceptive");
  EXPECT_EQ(back.seed, 7);
  EXPECT_TRUE(back.fell());
  EXPECT_EQ(back.message, s.message);
  ASSERT_EQ(back.segments.size(), 1u);
  EXPECT_DOUBLE_EQ(back.segments[0].var_pitch, 0.002);
  EXPECT_EQ(back.faults.at(0).second, 3);
  EXPECT_EQ(ToJson(back), ToJson(s));
}

TEST(AggregateTest, PhysicsArePerMetreOverEveryRunOfTheSet) {
  // Stumbles per metre pool the counts and distances of all runs (a stalled run included);
  // shares and power terms are means over runs.
  auto with_physics = [](RunSummary s, int stumbles, double distance, double copper) {
    SegmentPhysics p;
    p.name = "A";
    p.stumbles = stumbles;
    p.distance_m = distance;
    p.torque_limit_share = 0.1 * stumbles;
    p.power_w.copper = copper;
    p.cone_use.edge_slip = copper / 200.0;
    s.physics = {p};
    s.physics_total = p;
    s.physics_total.name = "total";
    return s;
  };
  std::vector<RunRecord> runs = {
      {"non-adaptive", 1, "d1", with_physics(MakeRun("non-adaptive", 1, 50.0, 0.004), 2, 1.0, 80.0),
       ""},
      {"non-adaptive", 2, "d2",
       with_physics(MakeRun("non-adaptive", 2, 0.0, 0.004, RunOutcome::kTimeout), 6, 0.25, 120.0),
       ""},
  };
  const auto j = nlohmann::json::parse(
      AggregateExperiment("testbed", 2, "non-adaptive", {"non-adaptive"}, runs));
  const auto& a = j["sets"]["non-adaptive"]["physics"]["A"];
  EXPECT_EQ(a["runs"].get<int>(), 2);
  EXPECT_NEAR(a["stumbles_per_m"].get<double>(), 8.0 / 1.25, 1e-12);
  EXPECT_NEAR(a["torque_limit_share"].get<double>(), 0.4, 1e-12);
  EXPECT_NEAR(a["power_w"]["copper"].get<double>(), 100.0, 1e-12);
  EXPECT_NEAR(a["cone_use"]["edge_slip"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["sets"]["non-adaptive"]["physics"]["total"]["stumbles_per_m"].get<double>(), 6.4,
              1e-12);
  // CoT statistics stay over the finished run only; its standard error needs two runs.
  EXPECT_TRUE(j["sets"]["non-adaptive"]["cot_se"].is_null());
}

TEST(AggregateTest, SummaryJsonRoundTripKeepsPhysicsAndTerrainSeed) {
  RunSummary s = MakeRun("combined", 3, 20.0, 0.001);
  s.terrain_seed = 3;
  s.terrain_from_run_seed = true;
  SegmentPhysics p;
  p.name = "A";
  p.toe_strikes = 4;
  p.overload_trips = 1;
  p.slip_speed = 0.01;
  p.power_w.gear = 12.5;
  p.power_w.total = 300.0;
  p.cone_use = {0.61, 0.07, 0.42};
  s.physics = {p};
  s.physics_total = p;
  s.physics_total.name = "total";
  s.stones = {17, 0.83, 20, 32};
  const RunSummary back = RunSummaryFromJson(ToJson(s));
  EXPECT_EQ(back.stones.count, 17);
  EXPECT_DOUBLE_EQ(back.stones.asleep_share, 0.83);
  EXPECT_EQ(back.stones.wakes, 32u);
  EXPECT_EQ(back.terrain_seed, 3u);
  EXPECT_TRUE(back.terrain_from_run_seed);
  ASSERT_EQ(back.physics.size(), 1u);
  EXPECT_EQ(back.physics[0].toe_strikes, 4);
  EXPECT_DOUBLE_EQ(back.physics[0].power_w.gear, 12.5);
  EXPECT_DOUBLE_EQ(back.physics[0].cone_use.at_edge, 0.07);
  EXPECT_DOUBLE_EQ(back.physics[0].cone_use.edge_slip, 0.42);
  EXPECT_EQ(back.physics_total.name, "total");
  EXPECT_EQ(ToJson(back), ToJson(s));
}

// Issue 12: a segment's "crossed" statistics pool every run that crossed it, finished or not,
// and a set's alignment fallback is the mean over its runs.
TEST(AggregateTest, CrossedSegmentsPoolEveryRunThatCrossedThem) {
  auto run = [](int seed, double cot, bool crossed, double torque, RunOutcome outcome) {
    RunSummary s = MakeRun("aligned", seed, cot, 0.001, outcome);
    s.segments[0].crossed = crossed;
    SegmentPhysics p;
    p.name = "A";
    p.joint_torque_rms = torque;
    p.distance_m = 1.0;
    s.physics = {p};
    s.alignment.stance_ticks = 1000;
    s.alignment.fallback_ticks = static_cast<std::uint64_t>(10 * seed);
    return s;
  };
  std::vector<RunRecord> runs = {
      {"aligned", 1, "d1", run(1, 20.0, true, 2.0, RunOutcome::kFinished), ""},
      {"aligned", 2, "d2", run(2, 24.0, true, 3.0, RunOutcome::kTimeout), ""},
      {"aligned", 3, "d3", run(3, 99.0, false, 9.0, RunOutcome::kTimeout), ""},
  };
  const auto j =
      nlohmann::json::parse(AggregateExperiment("slopes", 3, "aligned", {"aligned"}, runs));
  const auto& a = j["sets"]["aligned"]["crossed"]["A"];
  EXPECT_EQ(a["runs"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(a["cot_mean"].get<double>(), 22.0);
  EXPECT_DOUBLE_EQ(a["joint_torque_rms"].get<double>(), 2.5);
  // Finished runs only for the paper's statistics.
  EXPECT_DOUBLE_EQ(j["sets"]["aligned"]["segments"]["A"]["cot_mean"].get<double>(), 20.0);
  const auto& fb = j["sets"]["aligned"]["alignment_fallback_pct"];
  EXPECT_EQ(fb["runs"].get<int>(), 3);
  EXPECT_DOUBLE_EQ(fb["mean"].get<double>(), 2.0);
}

}  // namespace
}  // namespace weaver::experiments

namespace weaver::experiments {
namespace {

RunSummary WithOdometry(RunSummary s, double drift_pct, double ate_m, double yaw_drift_deg) {
  s.odometry.source = "leg-inertial";
  s.odometry.evaluated = true;
  s.odometry.errors.distance_m = 8.0;
  s.odometry.errors.drift_pct = drift_pct;
  s.odometry.errors.ate_m = ate_m;
  s.odometry.errors.yaw_drift_deg = yaw_drift_deg;
  s.odometry.errors.rpe_1m.mean = 0.01 * drift_pct;
  s.odometry.errors.rpe_1m.max = 0.02 * drift_pct;
  s.odometry.front_end.leg_velocity_checked = 100;
  s.odometry.front_end.leg_velocity_forward_ratio = 1.0 + 0.01 * drift_pct;
  s.odometry.front_end.leg_velocity_rms_forward = 0.001 * drift_pct;
  return s;
}

TEST(AggregateTest, OdometryFiguresAreSpreadOverEveryEvaluatedRun) {
  // A run that timed out still measured its odometry; ground-truth runs are not evaluated.
  std::vector<RunRecord> runs = {
      {"non-adaptive", 1, "d1",
       WithOdometry(MakeRun("non-adaptive", 1, 50.0, 0.004), 3.0, 0.1, 5.0), ""},
      {"non-adaptive", 2, "d2",
       WithOdometry(MakeRun("non-adaptive", 2, 0.0, 0.004, RunOutcome::kTimeout), 7.0, 0.3, -9.0),
       ""},
      {"combined", 1, "d3", MakeRun("combined", 1, 40.0, 0.002), ""},
  };
  const auto j = nlohmann::json::parse(
      AggregateExperiment("testbed", 2, "non-adaptive", {"non-adaptive", "combined"}, runs));
  const auto& o = j["sets"]["non-adaptive"]["odometry"];
  EXPECT_EQ(o["source"], "leg-inertial");
  EXPECT_TRUE(o["evaluated"].get<bool>());
  EXPECT_EQ(o["runs"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(o["drift_pct"]["mean"].get<double>(), 5.0);
  EXPECT_NEAR(o["drift_pct"]["std"].get<double>(), std::sqrt(8.0), 1e-12);
  EXPECT_DOUBLE_EQ(o["drift_pct"]["min"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(o["drift_pct"]["max"].get<double>(), 7.0);
  EXPECT_DOUBLE_EQ(o["ate_m"]["mean"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(o["yaw_drift_abs_deg"]["mean"].get<double>(), 7.0);  // |5| and |-9|
  EXPECT_DOUBLE_EQ(o["rpe_per_m_max"]["max"].get<double>(), 0.14);
  EXPECT_EQ(o["runs_above_paper_drift"].get<int>(), 1);  // 7 % > 4 %
  EXPECT_NEAR(o["leg_velocity_forward_ratio"]["mean"].get<double>(), 1.05, 1e-12);
  EXPECT_NEAR(o["leg_velocity_rms_forward_mps"]["max"].get<double>(), 0.007, 1e-12);
  EXPECT_DOUBLE_EQ(o["paper_drift_pct"]["mean"].get<double>(), 4.0);
  const auto& gt = j["sets"]["combined"]["odometry"];
  EXPECT_EQ(gt["source"], "ground-truth");
  EXPECT_FALSE(gt["evaluated"].get<bool>());
  EXPECT_EQ(gt["runs"].get<int>(), 0);
  EXPECT_TRUE(gt["drift_pct"]["mean"].is_null());
  EXPECT_TRUE(gt["leg_velocity_forward_ratio"]["mean"].is_null());
}

TEST(AggregateTest, SummaryJsonRoundTripKeepsTheOdometryEvaluation) {
  RunSummary s = WithOdometry(MakeRun("combined", 3, 20.0, 0.001), 2.5, 0.05, 1.5);
  s.odometry.errors.samples = 120;
  s.odometry.errors.ate_se3_m = std::nan("");  // a straight walk: SE(3) fit undetermined
  s.odometry.errors.rpe_by_length = {{0.8, 60, 0.02, 0.019, 0.05, 0.7}};
  const RunSummary back = RunSummaryFromJson(ToJson(s));
  EXPECT_TRUE(back.odometry.evaluated);
  EXPECT_EQ(back.odometry.source, "leg-inertial");
  EXPECT_EQ(back.odometry.errors.samples, 120);
  EXPECT_DOUBLE_EQ(back.odometry.errors.drift_pct, 2.5);
  EXPECT_TRUE(std::isnan(back.odometry.errors.ate_se3_m));
  ASSERT_EQ(back.odometry.errors.rpe_by_length.size(), 1u);
  EXPECT_EQ(back.odometry.errors.rpe_by_length[0].pairs, 60);
  EXPECT_EQ(ToJson(back), ToJson(s));
  EXPECT_FALSE(back.odometry.front_end.present);
  // The VIO front end's block, written and read through its field list.
  s.odometry.front_end = {true, 151,  120,  0.98, 150.0, 23.6, 126.4,
                          87.1, 38.0, 0.14, 71.4, 36.7,  20.9};
  const RunSummary with_front_end = RunSummaryFromJson(ToJson(s));
  const VioFrontEndSummary& f = with_front_end.odometry.front_end;
  EXPECT_TRUE(f.present);
  EXPECT_EQ(f.frames, 151u);
  EXPECT_EQ(f.blind_frames, 120u);
  EXPECT_DOUBLE_EQ(f.leg_factor_share, 0.98);
  EXPECT_DOUBLE_EQ(f.tracked, 23.6);
  EXPECT_DOUBLE_EQ(f.stereo_matched, 0.14);
  EXPECT_DOUBLE_EQ(f.stereo_refine_failed, 20.9);
  EXPECT_EQ(ToJson(with_front_end), ToJson(s));
  // A summary from before the evaluation: drift_pct only, read as measured.
  const RunSummary old = RunSummaryFromJson(
      R"({"scenario": "testbed", "mode": "combined", "seed": 1, "segments": [],
          "odometry": {"source": "leg-inertial", "drift_pct": 3.2}})");
  EXPECT_TRUE(old.odometry.evaluated);
  EXPECT_DOUBLE_EQ(old.odometry.errors.drift_pct, 3.2);
  EXPECT_TRUE(std::isnan(old.odometry.errors.ate_m));
}

}  // namespace
}  // namespace weaver::experiments
