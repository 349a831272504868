/// `weaver bench`: the performance figures of DESIGN.md, measured in one process so that the
/// ratios (full stack vs physics alone) share the machine's state.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "weaver/experiments/closed_loop.h"
#include "weaver/experiments/commands.h"
#include "weaver/experiments/weaver_config.h"
#include "weaver/kinematics/leg_kinematics.h"
#include "weaver/perception/stereo.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/simulated_robot.h"
#include "weaver/sim/terrain.h"
#include "weaver/sim/world.h"
#include "weaver/stack/controller.h"
#include "weaver/vio/vio_types.h"

namespace weaver::experiments {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// Repeats `body` until `budget` seconds have passed; returns seconds per call.
template <class F>
double TimePerCall(double budget, F&& body) {
  int n = 0;
  const auto start = Clock::now();
  auto now = start;
  do {
    body();
    ++n;
    now = Clock::now();
  } while (Seconds(start, now) < budget);
  return Seconds(start, now) / n;
}

volatile double g_sink = 0.0;

// IK of all six legs around the nominal stance.
double IkMicros(const model::RobotModel& model, double budget) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  std::vector<std::array<Vec3, kNumLegs>> targets(64);
  for (auto& t : targets) {
    for (LegId leg : kAllLegs) t[Idx(leg)] = model.p_LF_stance(leg) + Vec3(u(rng), u(rng), u(rng));
  }
  std::size_t k = 0;
  const double s = TimePerCall(budget, [&] {
    const auto& t = targets[k++ % targets.size()];
    for (LegId leg : kAllLegs) {
      g_sink = g_sink + kinematics::SolveLegIk(model.leg_geometry(), t[Idx(leg)],
                                               kinematics::FootOrientation{})
                            .q[2];
    }
  });
  return s * 1e6;
}

// Physics alone: constant standing goals.
double PhysicsOnlyRtf(const WeaverConfig& config, const model::RobotModel& model,
                      const sim::Terrain& terrain, double budget) {
  sim::World world(model, config.sim, terrain, config.camera, 1);
  world.SetJointGoals(world.standing_pose());
  const auto start = Clock::now();
  const double t0 = world.time();
  while (Seconds(start, Clock::now()) < budget) world.Step();
  return (world.time() - t0) / Seconds(start, Clock::now());
}

// The full stack walking the testbed in the closed loop, cameras at their rate: real-time
// factor, and the distribution of Controller::Update alone (stereo frames timed apart). The
// simulation is deterministic, so the same walk is run kTickRepeats times and each tick's
// minimum wall time is kept: on a shared machine that removes the preemption by other
// processes from the tick figures without hiding the tick's own cost.
constexpr int kTickRepeats = 3;
// The ticks after each stereo frame counted apart in the tick figures.
constexpr int kTicksAfterFrame = 2;
// Walks that time every stage of Update (separately: the stage clocks add to the tick).
constexpr int kStageRepeats = 2;

// One closed-loop walk of the testbed with a fresh robot and controller.
struct Walk {
  LoopResult loop;
  double wall_s = 0.0;
  double sim_s = 0.0;
  vio::VioCounters vio;  ///< the visual-inertial odometry's frame count and times
};
Walk WalkOnce(const WeaverConfig& config, const model::RobotModel& model,
              const sim::Terrain& terrain, const LoopOptions& options) {
  sim::SimulatedRobot robot(model, config.sim, terrain, 1, true);
  stack::Controller controller(config.stack, model);
  controller.SetPath(terrain.waypoints);
  const auto start = Clock::now();
  Walk walk;
  walk.loop = RunClosedLoop(robot, controller, options);
  walk.wall_s = Seconds(start, Clock::now());
  walk.sim_s = robot.world().time();
  if (controller.vio_counters() != nullptr) walk.vio = *controller.vio_counters();
  return walk;
}

// Each tick's minimum over walks of the same length (shorter walks end the comparison).
std::vector<double> TickMinimum(const std::vector<std::vector<double>>& walks) {
  if (walks.empty()) return {};
  std::vector<double> m = walks.front();
  for (const std::vector<double>& w : walks) {
    m.resize(std::min(m.size(), w.size()));
    for (std::size_t i = 0; i < m.size(); ++i) m[i] = std::min(m[i], w[i]);
  }
  return m;
}

// p50, p99 and max of each stage of Update, each tick's minimum over kStageRepeats walks.
nlohmann::json StageFigures(const WeaverConfig& config, const model::RobotModel& model,
                            const sim::Terrain& terrain, LoopOptions options) {
  options.time_ticks = false;
  options.time_stages = true;
  std::vector<std::vector<stack::StageTimes>> walks;
  for (int r = 0; r < kStageRepeats; ++r) {
    walks.push_back(WalkOnce(config, model, terrain, options).loop.stage_us);
  }
  nlohmann::json out = nlohmann::json::object();
  for (int k = 0; k < stack::kNumControllerStages; ++k) {
    std::vector<std::vector<double>> per_walk;
    for (const auto& w : walks) {
      std::vector<double> v;
      v.reserve(w.size());
      for (const stack::StageTimes& t : w) v.push_back(t[static_cast<std::size_t>(k)]);
      per_walk.push_back(std::move(v));
    }
    const std::vector<double> us = TickMinimum(per_walk);
    out[stack::kControllerStageNames[static_cast<std::size_t>(k)]] = {
        {"p50", Percentile(us, 50.0)},
        {"p99", Percentile(us, 99.0)},
        {"max", Percentile(us, 100.0)}};
  }
  return out;
}

void FullStack(const WeaverConfig& config, const model::RobotModel& model,
               const sim::Terrain& terrain, double budget, nlohmann::json* j) {
  LoopOptions options;
  // Stand (controller.startup_time, vio.stand_time with the odometry), then walk long enough
  // for many foot-plane changes (~2 per stride).
  options.max_time_s = config.stack.stand_time() + 10.0 * std::max(1.0, budget);
  options.time_ticks = true;
  options.reserve_ticks =
      static_cast<std::size_t>(options.max_time_s * config.sim.physics.control_rate) + 16;
  std::vector<std::vector<double>> tick_walks;
  Walk first;
  for (int repeat = 0; repeat < kTickRepeats; ++repeat) {
    Walk walk = WalkOnce(config, model, terrain, options);
    tick_walks.push_back(walk.loop.tick_us);
    if (repeat == 0) first = std::move(walk);
  }
  (*j)["full_stack_rtf"] = first.sim_s / first.wall_s;
  (*j)["odometry"] = estimation::OdometrySourceName(config.stack.controller.odometry);
  // One stereo frame through the visual-inertial odometry (tracking, window solve), in the
  // walk: its mean and its worst frame.
  if (first.vio.frames > 0) {
    (*j)["vio_frame_ms"] = first.vio.frame_ms_sum / static_cast<double>(first.vio.frames);
    (*j)["vio_frame_max_ms"] = first.vio.frame_ms_max;
    (*j)["vio_frames"] = first.vio.frames;
  }
  (*j)["controller_tick_single_run_p99_us"] = Percentile(first.loop.tick_us, 99.0);
  (*j)["controller_tick_single_run_max_us"] = Percentile(first.loop.tick_us, 100.0);
  const std::vector<double> us = TickMinimum(tick_walks);
  (*j)["controller_tick_us"] =
      us.empty() ? 0.0
                 : std::accumulate(us.begin(), us.end(), 0.0) / static_cast<double>(us.size());
  (*j)["controller_tick_p50_us"] = Percentile(us, 50.0);
  (*j)["controller_tick_p99_us"] = Percentile(us, 99.0);
  (*j)["controller_tick_max_us"] = Percentile(us, 100.0);
  (*j)["controller_ticks_timed"] = us.size();
  // Where the tail sits: the ticks right after a stereo frame (the camera's milliseconds of
  // rendering and odometry leave the machine's caches cold) against the rest.
  const TickSplit split = SplitTicksByFrames(us, first.loop.frame_after_tick, kTicksAfterFrame);
  (*j)["controller_tick_after_frame_p50_us"] = Percentile(split.after_frame, 50.0);
  (*j)["controller_tick_after_frame_p99_us"] = Percentile(split.after_frame, 99.0);
  (*j)["controller_tick_between_frames_p50_us"] = Percentile(split.between_frames, 50.0);
  (*j)["controller_tick_between_frames_p99_us"] = Percentile(split.between_frames, 99.0);
  (*j)["controller_ticks_after_frame"] = kTicksAfterFrame;
  (*j)["controller_tick_repeats"] = kTickRepeats;
  (*j)["controller_stage_us"] = StageFigures(config, model, terrain, options);
  (*j)["controller_stage_repeats"] = kStageRepeats;
  const LoopResult& loop = first.loop;
  // Rendering and stereo matching alone, at the start of the course.
  sim::SimulatedRobot robot(model, config.sim, terrain, 1, true);
  if (loop.frames == 0) {
    (*j)["render_error"] = robot.camera_error();
    return;
  }
  (*j)["perception_frame_ms"] = 1e3 * loop.stereo_frame_s / static_cast<double>(loop.frames);
  stack::StereoFrame frame;
  (*j)["render_backend"] = robot.camera_backend();
  (*j)["render_frame_ms"] = 1e3 * TimePerCall(budget, [&] { robot.RenderStereo(&frame); });
  perception::StereoMatcher matcher(config.stack.exteroceptive.stereo);
  const perception::StereoImages images{frame.left, frame.right, frame.channels, frame.bottom_up};
  (*j)["stereo_frame_ms"] =
      1e3 * TimePerCall(budget, [&] { matcher.Match(images, model.camera_intrinsics()); });
}

}  // namespace

int BenchCommand(const BenchOptions& o) {
  // The full stack as the issue defines it: physics, rendering, the visual-inertial odometry,
  // perception and control.
  // The overrides apply on top of that (a --set controller.odometry=... replaces it).
  WeaverConfig base;
  base.stack.controller.odometry = estimation::OdometrySource::kVio;
  // The figures are of a walking robot: the stand in which the odometry learns the gyro's bias
  // (vio.stand_time) is cut to the controller's startup, as before it existed.
  base.stack.vio.stand_time = base.stack.controller.startup_time;
  const WeaverConfig config = ApplyWeaverOverrides(base, o.overrides);
  const model::RobotModel model(config.stack.robot, config.camera);
  nlohmann::json j;
  j["build"] =
#ifdef NDEBUG
      "release";
#else
      "debug (figures not representative)";
#endif
  j["overrides"] = o.overrides;
  j["ik_us"] = IkMicros(model, o.seconds);
  const sim::Terrain terrain = sim::BuildTerrain(sim::LoadScenario("testbed"));
  j["physics_only_rtf"] = PhysicsOnlyRtf(config, model, terrain, o.seconds);
  FullStack(config, model, terrain, o.seconds, &j);
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (const auto& [k, v] : j.items()) std::printf("%-24s %s\n", k.c_str(), v.dump().c_str());
  }
  return 0;
}

}  // namespace weaver::experiments
