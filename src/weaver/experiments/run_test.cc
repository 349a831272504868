// Closed-loop simulation tests: the whole stack walking the simulated robot in small scenes.

#include "weaver/experiments/run.h"

#include <gtest/gtest.h>

#include <cmath>

#include "weaver/common/config.h"
#include "weaver/experiments/closed_loop.h"
#include "weaver/experiments/weaver_config.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/simulated_robot.h"
#include "weaver/sim/terrain.h"

namespace weaver::experiments {
namespace {

std::string Data(const std::string& name) {
  return std::string(WEAVER_SOURCE_DIR) + "/tests/data/" + name;
}

// Short tests: no cameras where the mode does not use them, and navigation on the simulator's
// pose (the visual-inertial odometry has its own closed-loop test below).
WeaverConfig FastConfig() {
  WeaverConfig c;
  c.runner.perception_in_all_modes = false;
  c.stack.controller.odometry = estimation::OdometrySource::kGroundTruth;
  return c;
}

// The visual-inertial odometry, closed loop: the robot walks the testbed's first segments on its
// own estimate. Bounds: about the worst final error (0.14 m) and ATE (0.08 m) of a 15-run
// testbed campaign (docs/results.md) with margin; a walk of 2-3 m keeps them too.
TEST(RunTest, NavigatesOnTheVisualInertialOdometryWithLittleDrift) {
  WeaverConfig config;
  config.runner.perception_in_all_modes = false;
  config.stack.controller.odometry = estimation::OdometrySource::kVio;
  RunRequest r;
  r.scenario = "testbed";
  r.mode = "non-adaptive";
  r.seed = 3;
  r.max_time_s = 20.0;
  const RunSummary s = RunScenario(config, r);
  EXPECT_FALSE(s.fell()) << s.message;
  EXPECT_EQ(s.odometry.source, "vio");
  ASSERT_TRUE(s.odometry.evaluated);
  EXPECT_GT(s.odometry.errors.distance_m, 1.5);
  EXPECT_LT(s.odometry.errors.final_error_m, 0.2)
      << "over " << s.odometry.errors.distance_m << " m";
  EXPECT_LT(s.odometry.errors.ate_m, 0.12);
  bool frames_seen = false;
  for (const auto& [name, count] : s.faults) {
    if (name == "vio_frames") frames_seen = count >= 90;  // 5 Hz for about 19 s of walking
    if (name == "safe_stop_ticks") {
      EXPECT_EQ(count, 0) << "the odometry stopped the robot";
    }
  }
  EXPECT_TRUE(frames_seen);
  // The front end's per-frame figures: on the testbed's textured ground most features are
  // tracked from frame to frame and most have a left-right match.
  const VioFrontEndSummary& f = s.odometry.front_end;
  ASSERT_TRUE(f.present);
  EXPECT_GE(f.frames, 90u);
  EXPECT_LT(f.blind_frames, f.frames / 10);
  // Most keyframes carry the legs' velocity: all but those whose 0.1 s had a tick without a
  // loaded stance foot or whose loaded stance feet carried less than half the weight on
  // average (vio.leg_min_support: 0.63 measured here; 0.83 before that gate; before the
  // velocity was taken over the period ending at the frame, one in fifteen had it).
  EXPECT_GT(f.leg_factor_share, 0.5);
  EXPECT_GT(f.leg_velocity_checked, 50u);  // compared against the truth (the next test)
  EXPECT_GT(f.features, 100.0);
  EXPECT_GT(f.tracked, 0.5 * f.features);
  EXPECT_GT(f.stereo_matched, 0.5);
  EXPECT_LE(f.stereo_matched, 1.0);
}

// The VIO beside ground-truth navigation (controller.vio_beside_truth): it is judged against the
// truth, and the robot walks exactly the run it walks without it, so estimator variants can be
// compared on one path. The exteroceptive mode renders the cameras either way.
TEST(RunTest, TheVioBesideTheTruthIsJudgedButNeverSteers) {
  WeaverConfig config = FastConfig();
  RunRequest r;
  r.scenario = Data("flat_1m.yaml");
  r.mode = "exteroceptive";
  r.max_time_s = 8.0;
  const RunSummary alone = RunScenario(config, r);
  config.stack.controller.vio_beside_truth = true;
  const RunSummary beside = RunScenario(config, r);
  EXPECT_FALSE(alone.odometry.evaluated);
  EXPECT_EQ(beside.odometry.source, "vio-beside-ground-truth");
  ASSERT_TRUE(beside.odometry.evaluated);
  EXPECT_GT(beside.odometry.errors.distance_m, 0.5);
  EXPECT_LT(beside.odometry.errors.final_error_m, 0.1);
  EXPECT_GT(beside.odometry.front_end.frames, 30u);
  // The same walk to the last bit.
  EXPECT_EQ(beside.distance_m, alone.distance_m);
  EXPECT_EQ(beside.cot_mean, alone.cot_mean);
  EXPECT_EQ(beside.time_s, alone.time_s);
  ASSERT_EQ(beside.segments.size(), alone.segments.size());
  for (std::size_t i = 0; i < alone.segments.size(); ++i) {
    EXPECT_EQ(beside.segments[i].var_roll, alone.segments[i].var_roll) << i;
  }
}

// Beside the truth only: on the VIO itself there is nothing to be beside (exit 2 from the CLI).
TEST(RunTest, TheVioBesideTheTruthNeedsGroundTruthNavigation) {
  WeaverConfig config;
  config.stack.controller.odometry = estimation::OdometrySource::kVio;
  config.stack.controller.vio_beside_truth = true;
  EXPECT_THROW(ApplyWeaverOverrides(config, {"controller.startup_time=1.0"}), ConfigError);
}

TEST(RunTest, WalksOneMetreStraightOnFlatGround) {
  RunRequest r;
  r.scenario = Data("flat_1m.yaml");
  r.mode = "non-adaptive";
  r.max_time_s = 30.0;
  const RunSummary s = RunScenario(FastConfig(), r);
  EXPECT_TRUE(s.finished()) << s.message;
  EXPECT_NEAR(s.distance_m, 1.0, 0.1);
  // Non-adaptive stride: f = 0.6 Hz, stride length capped at 0.16 m -> at most 0.192 m/s.
  EXPECT_GT(s.velocity_mean, 0.05);
  EXPECT_LT(s.velocity_mean, 0.2);
  EXPECT_EQ(s.faults.at(2).first, "ik_out_of_reach");
  EXPECT_EQ(s.faults.at(2).second, 0);
  EXPECT_TRUE(std::isfinite(s.cot_mean));
}

// The legs' velocity factor against the truth on flat ground (leg_velocity_check.h): on feet
// aligned to the buses' common instant (estimation/bus_aligned_feet.h) the legs see the body's
// forward speed within 3 % and within 1 cm/s RMS per axis (measured 0.997 and 0.004 on the flat
// calibration course); differencing the two staggered buses' feet tick by tick made it 5.5 %
// short with 1.7 cm/s RMS.
TEST(RunTest, TheLegsSeeTheBodysSpeedOnFlatGround) {
  RunRequest r;
  r.scenario = Data("flat_1m.yaml");
  r.mode = "non-adaptive";
  r.max_time_s = 30.0;
  WeaverConfig config;
  config.runner.perception_in_all_modes = false;
  const RunSummary s = RunScenario(config, r);
  EXPECT_TRUE(s.finished()) << s.message;
  EXPECT_EQ(s.odometry.source, "vio");
  const VioFrontEndSummary& f = s.odometry.front_end;
  ASSERT_TRUE(f.present);
  EXPECT_GT(f.leg_velocity_checked, 20u);
  EXPECT_NEAR(f.leg_velocity_forward_ratio, 1.0, 0.03);
  EXPECT_LT(f.leg_velocity_rms_forward, 0.01);
  EXPECT_LT(f.leg_velocity_rms_lateral, 0.01);
}

// The benchmark's stage timer: one entry per tick, every stage timed once the robot walks, and
// the stages of a tick fit inside it (the tick is timed in the same loop, clocks included).
TEST(RunTest, StageTimerTimesEveryStageOfEveryTick) {
  const WeaverConfig config = FastConfig();
  const model::RobotModel model(config.stack.robot, config.camera);
  const sim::Terrain terrain = sim::BuildTerrain(sim::LoadScenario(Data("flat_1m.yaml")));
  sim::SimulatedRobot robot(model, config.sim, terrain, 1, false);
  stack::Controller controller(config.stack, model);
  controller.SetPath(terrain.waypoints);
  LoopOptions options;
  options.max_time_s = config.stack.controller.startup_time + 1.0;
  options.time_ticks = true;
  options.time_stages = true;
  options.reserve_ticks = 400;
  const LoopResult loop = RunClosedLoop(robot, controller, options);
  ASSERT_EQ(loop.stage_us.size(), loop.ticks);
  ASSERT_EQ(loop.tick_us.size(), loop.ticks);
  const stack::StageTimes& last = loop.stage_us.back();
  for (int k = 0; k < stack::kNumControllerStages; ++k) {
    EXPECT_GT(last[static_cast<std::size_t>(k)], 0.0) << stack::kControllerStageNames[k];
  }
  for (std::size_t i = 0; i < loop.ticks; ++i) {
    double sum = 0.0;
    for (double us : loop.stage_us[i]) sum += us;
    EXPECT_LE(sum, loop.tick_us[i]) << "tick " << i;
  }
}

TEST(RunTest, StepsOntoBlocks) {
  RunRequest r;
  r.scenario = Data("step_block.yaml");
  r.mode = "non-adaptive";
  r.max_time_s = 60.0;
  const RunSummary s = RunScenario(FastConfig(), r);
  EXPECT_TRUE(s.finished()) << s.message;
  ASSERT_EQ(s.segments.size(), 2u);
  EXPECT_TRUE(s.segments[1].visited);
  EXPECT_GT(s.segments[1].distance_m, 0.8);
}

TEST(RunTest, TheRunSeedDrawsTheTerrainUnlessItIsFixed) {
  RunRequest r;
  r.scenario = Data("step_block.yaml");  // scenario seed 5
  r.seed = 8;
  EXPECT_EQ(RunTerrainSeed(r), std::optional<std::uint32_t>(8u));
  r.fixed_terrain = true;
  EXPECT_EQ(RunTerrainSeed(r), std::nullopt);
  // A run records the draw it walked on (a 0.1 s run: setup and the summary only).
  r.max_time_s = 0.1;
  RunSummary s = RunScenario(FastConfig(), r);
  EXPECT_EQ(s.terrain_seed, 5u);
  EXPECT_FALSE(s.terrain_from_run_seed);
  r.fixed_terrain = false;
  s = RunScenario(FastConfig(), r);
  EXPECT_EQ(s.terrain_seed, 8u);
  EXPECT_TRUE(s.terrain_from_run_seed);
}

TEST(RunTest, UnknownModeIsBadInput) {
  RunRequest r;
  r.scenario = Data("flat_1m.yaml");
  r.mode = "turbo";
  EXPECT_THROW(RunScenario(FastConfig(), r), ConfigError);
}

}  // namespace
}  // namespace weaver::experiments
