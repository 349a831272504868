#include "weaver/experiments/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "weaver/adaptation/adaptation.h"
#include "weaver/common/angles.h"
#include "weaver/experiments/closed_loop.h"
#include "weaver/experiments/fault_summary.h"
#include "weaver/experiments/leg_velocity_check.h"
#include "weaver/experiments/recorder.h"
#include "weaver/experiments/recording.h"
#include "weaver/experiments/run_odometry.h"
#include "weaver/experiments/text_file.h"
#include "weaver/experiments/vio_replay.h"
#include "weaver/gait/gait_schedule.h"
#include "weaver/model/robot_model.h"
#include "weaver/navigation/path_follower.h"
#include "weaver/perception/image_io.h"
#include "weaver/sim/diagnostics.h"
#include "weaver/sim/mjcf.h"
#include "weaver/sim/power.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/simulated_robot.h"
#include "weaver/sim/terrain.h"
#include "weaver/stack/controller.h"
#include "weaver/stack/fault_injector.h"
#include "weaver/stack/vio_feed.h"
#include "weaver/vio/odometry_log.h"
#include "weaver/vio/vio_types.h"

namespace weaver::experiments {

namespace {

using WallClock = std::chrono::steady_clock;

/// The summary's diagnostics and power of one segment (sim/diagnostics.h, sim/power.h).
SegmentPhysics PhysicsOf(const sim::SegmentDiagnostics& s, const sim::PowerEnergy& e) {
  SegmentPhysics p;
  p.name = s.name;
  p.toe_strikes = s.toe_strikes;
  p.stumbles = s.stumbles;
  p.overload_trips = s.overload_trips;
  p.stance_slip_m = s.stance_slip_m;
  p.slip_speed = s.slip_speed();
  p.torque_limit_share = s.torque_limit_share();
  p.joint_torque_rms = s.torque_rms();
  p.speed_lost = s.speed_lost();
  p.distance_m = s.distance_m;
  p.time_s = s.time_s;
  p.stance_time_s = s.stance_time_s;
  p.contact_timing = {s.swing_share(s.late_liftoff_s), s.swing_share(s.early_touchdown_s),
                      s.stance_share(s.late_touchdown_s), s.stance_share(s.early_liftoff_s)};
  p.cone_use = {s.friction_use(), s.cone_edge_share(), s.edge_slip_share()};
  for (int j = 0; j < kJointsPerLeg; ++j) {
    p.torque_by_joint[static_cast<std::size_t>(j)] = {
        s.torque_mean_of_type(j), s.torque_rms_of_type(j),
        s.torque_peak_by_type[static_cast<std::size_t>(j)]};
  }
  p.power_w = {e.Mean(e.computers), e.Mean(e.peripherals), e.Mean(e.electronics),
               e.Mean(e.copper),    e.Mean(e.gear),        e.Mean(e.mechanical),
               e.Mean(e.absorbed),  e.Mean(e.regulator),   e.Mean(e.total)};
  return p;
}

void AddPhysics(const sim::Diagnostics& d, const sim::PowerAccumulator& p, RunSummary* summary) {
  for (std::size_t i = 0; i < d.segments().size(); ++i) {
    summary->physics.push_back(PhysicsOf(d.segments()[i], p.segments()[i]));
  }
  summary->physics_total = PhysicsOf(d.total(), p.total());
  summary->physics_total.name = "total";
}

/// diagnostics.json: per servo, time at the torque limit and Overload errors over the run (the
/// per-segment diagnostics are in summary.json "physics").
std::string DiagnosticsJson(const sim::Diagnostics& d) {
  nlohmann::json j;
  for (int i = 0; i < kNumJoints; ++i) {
    const std::string name = sim::JointName(static_cast<LegId>(i / kJointsPerLeg),
                                            static_cast<JointId>(i % kJointsPerLeg));
    j["by_joint"][name] = {
        {"torque_limit_s", d.torque_limit_s_by_joint()[static_cast<std::size_t>(i)]},
        {"overload_trips", d.overload_trips_by_joint()[static_cast<std::size_t>(i)]}};
  }
  return j.dump(2) + "\n";
}

adaptation::AdaptationMode ParseModeOrThrow(const std::string& mode) {
  const std::optional<adaptation::AdaptationMode> parsed = adaptation::ParseMode(mode);
  if (!parsed) {
    throw ConfigError("command line", {"--mode: value '" + mode +
                                       "' is not one of {non-adaptive, exteroceptive, "
                                       "proprioceptive, combined}"});
  }
  return *parsed;
}

// The body pose the course starts from, as the runner knows it (the start of the course).
estimation::PoseEstimate StartPose(const sim::World& world) {
  estimation::PoseEstimate initial;
  const RollPitchYaw rpy = ToRollPitchYaw(world.X_WB().linear());
  initial.p_WB = world.X_WB().translation();
  initial.roll = rpy.roll;
  initial.pitch = rpy.pitch;
  initial.yaw = rpy.yaw;
  initial.valid = true;
  return initial;
}

// The ground-truth view of one tick for the recorder.
TickView ViewOf(const sim::SimulatedRobot& robot, const sim::Terrain& terrain,
                const stack::Measurements& m, const stack::Controller& controller) {
  const sim::World& world = robot.world();
  TickView v;
  v.t = world.time();
  v.X_WB = world.X_WB();
  v.rpy_WB = ToRollPitchYaw(v.X_WB.linear());
  v.speed = world.v_WB().head<2>().norm();
  v.power = world.power().total;
  v.voltage = world.power().voltage;
  v.current = world.power().current;
  v.segment = terrain.SegmentAt(v.X_WB.translation().x());
  v.m = &m;
  v.c = &controller.data();
  v.estimate = &controller.evaluated_pose();
  v.frame = &controller.last_frame();
  return v;
}

// Outcome and message of a loop that ended.
std::string Fixed(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", x);
  return buf;
}

// `goal_W`: the path's last waypoint. The simulator's pose judges a finish the controller
// declared on its own estimate.
void SetOutcome(const LoopResult& loop, const sim::SimulatedRobot& robot,
                const stack::Controller& controller, const sim::Terrain& terrain,
                const Vec2& goal_W, double acceptance_radius, RunSummary* summary) {
  const sim::World& world = robot.world();
  summary->outcome = RunOutcome::kTimeout;
  summary->message = "time limit reached";
  const Vec2 p_WB = world.X_WB().translation().head<2>();
  if (loop.end == LoopEnd::kFinished &&
      JudgeFinish(p_WB, goal_W, acceptance_radius) == RunOutcome::kShortOfGoal) {
    summary->outcome = RunOutcome::kShortOfGoal;
    summary->message = "reached the last waypoint by its estimate, but the body is " +
                       Fixed((p_WB - goal_W).norm()) +
                       " m from it in truth (circle of acceptance " + Fixed(acceptance_radius) +
                       " m): the odometry's error";
  } else if (loop.end == LoopEnd::kFinished) {
    summary->outcome = RunOutcome::kFinished;
    summary->message = "reached the last waypoint";
  } else if (loop.end == LoopEnd::kStopped && robot.last_step() == sim::StepStatus::kDiverged) {
    summary->outcome = RunOutcome::kFailed;
    summary->message = "simulation diverged: " + world.failure();
  } else if (loop.end == LoopEnd::kSafeStop) {
    summary->outcome = RunOutcome::kStopped;
    summary->message =
        "safe stop: " + std::string(stack::DetectionName(controller.supervisor().stop_reason())) +
        " at t = " + Fixed(controller.supervisor().stop_time()) + " s; sat down, torque off";
  } else if (loop.end == LoopEnd::kObserver) {
    summary->outcome = RunOutcome::kInterrupted;
    summary->message = "interrupted by a signal; results written up to here";
  } else if (loop.end == LoopEnd::kStopped) {
    summary->outcome = RunOutcome::kFell;
    const Pose3 X = world.X_WB();
    char buf[160];
    std::snprintf(
        buf, sizeof(buf), "fell at x = %.2f m: tilt %.2f rad, body height %.3f m",
        X.translation().x(), std::acos(std::clamp(X.linear()(2, 2), -1.0, 1.0)),
        X.translation().z() - terrain.hfield.HeightAt(X.translation().x(), X.translation().y()));
    summary->message = buf;
  }
}

// Progress line on stderr, at most once per wall second.
class Progress {
 public:
  Progress(const RunRequest& request, const sim::Terrain& terrain)
      : request_(request), terrain_(terrain), start_(WallClock::now()) {}
  void Show(double t, double x) {
    if (!request_.progress) return;
    const double wall = std::chrono::duration<double>(WallClock::now() - start_).count();
    if (wall < next_) return;
    next_ = wall + 1.0;
    const int seg = terrain_.SegmentAt(x);
    std::fprintf(stderr, "\r[%s seed %d] t = %6.1f s  x = %5.2f / %.2f m  segment %s  ",
                 request_.mode.c_str(), request_.seed, t, x, terrain_.length(),
                 seg >= 0 ? terrain_.segments[static_cast<std::size_t>(seg)].name.c_str() : "-");
  }
  void End() const {
    if (request_.progress) std::fprintf(stderr, "\n");
  }

 private:
  const RunRequest& request_;
  const sim::Terrain& terrain_;
  WallClock::time_point start_;
  double next_ = 0.0;
};

// Summary figures: (23) over the walk, per-segment metrics, odometry errors, faults.
void Summarise(const sim::SimulatedRobot& robot, const stack::Controller& controller,
               const Recorder& recorder, double x_start, RunSummary* summary) {
  const sim::World& world = robot.world();
  const MetricAccumulator& metrics = recorder.metrics();
  summary->time_s = world.time();
  summary->distance_m = world.X_WB().translation().x() - x_start;
  summary->cot_mean = metrics.cot_mean();
  const double walk_time = metrics.count() >= 2 ? metrics.last().t - metrics.first().t : 0.0;
  summary->velocity_mean = walk_time > 0 ? (metrics.last().x - metrics.first().x) / walk_time : 0.0;
  summary->odometry = EvaluateOdometry(world, controller, recorder);
  summary->segments = metrics.segment_metrics();
  summary->faults = FaultList(controller.faults());
  summary->alignment = AlignmentOf(controller);
}

// The summary's identity and labels; writes config.yaml and makes the output folders.
RunSummary StartSummary(const WeaverConfig& config, const RunRequest& request,
                        const sim::Scenario& scenario) {
  RunSummary summary;
  summary.scenario = scenario.name;
  summary.mode = request.mode;
  summary.seed = request.seed;
  const stack::ControllerConfig& cc = config.stack.controller;
  summary.odometry.source = EvaluatedSourceName(cc);
  AddOdometryLabels(cc, &summary);
  summary.approximations.push_back(
      "imu: the 3DM-GX3-25's attitude is modelled from its gyro and accelerometer alone; yaw "
      "has no magnetometer correction and drifts with the gyro bias (sim/sensors.h)");
  if (!request.out_dir.empty()) {
    const std::filesystem::path out = request.out_dir;
    std::filesystem::create_directories(out);
    WriteAtomically(out / "config.yaml", WeaverConfigYaml(config));
  }
  if (!request.frames_dir.empty()) std::filesystem::create_directories(request.frames_dir);
  return summary;
}

// Writes one left camera image per frame into frames_dir (when set).
void DumpFrame(const RunRequest& request, const stack::StereoFrame& frame) {
  if (request.frames_dir.empty()) return;
  char name[64];
  std::snprintf(name, sizeof(name), "left_%07.2f.png", frame.stamp);
  perception::WriteRgbPng((std::filesystem::path(request.frames_dir) / name).string(), frame.left,
                          frame.width, frame.height);
}

// Cameras: the simulated robot renders a visual model with the grass (never in physics).
bool NeedsCamera(adaptation::AdaptationMode mode) {
  return mode == adaptation::AdaptationMode::kExteroceptive ||
         mode == adaptation::AdaptationMode::kCombined;
}

// A mode that sees needs the cameras; any other mode walks without them, labelled.
void CheckCamera(const sim::SimulatedRobot& robot, bool needs_camera, RunSummary* summary) {
  if (robot.camera_error().empty()) return;
  if (needs_camera) throw std::runtime_error("stereo cameras unavailable: " + robot.camera_error());
  summary->approximations.push_back("no stereo camera: " + robot.camera_error());
}

// Loose stones that slept (sim/stone_sleep.h): labelled, and how much in summary.json "stones".
void AddStoneSummary(const sim::World& world, RunSummary* summary) {
  const sim::StoneSleepCounters& c = world.stone_sleep().counters();
  if (c.stones == 0) return;
  const double total = c.asleep_stone_s + c.awake_stone_s;
  summary->stones = {c.stones, total > 0.0 ? c.asleep_stone_s / total : 0.0, c.sleeps, c.wakes};
  summary->approximations.emplace_back(
      "stones: loose stones sleep while at rest with nothing near them (sim/stone_sleep.h: no "
      "contacts and held in place, woken before a robot geom or a moving stone reaches them; "
      "summary.json stones gives the share of stone-time asleep)");
}

// The scenario's faults, injected between the simulated robot and the controller: a fault
// bound to a segment starts where that segment begins.
struct ScheduledFaults {
  std::vector<stack::FaultSpec> specs;
  std::vector<std::string> segments;  ///< per spec, its scenario segment ("" for none)
};

ScheduledFaults ScheduleFaults(const sim::Scenario& scenario, const sim::Terrain& terrain) {
  ScheduledFaults faults;
  for (const sim::ScheduledFault& f : scenario.faults) {
    stack::FaultSpec spec = f.spec;
    for (const auto& seg : terrain.segments) {
      if (!f.segment.empty() && seg.name == f.segment) spec.at_x = seg.x_begin;
    }
    faults.specs.push_back(spec);
    faults.segments.push_back(f.segment);
  }
  return faults;
}

// Labels of injected faults and of a soak's laps (summary.json "approximations").
void AddFaultAndLapLabels(bool injects_faults, int laps, RunSummary* summary) {
  if (injects_faults) {
    summary->approximations.push_back(
        "faults: injected at the robot interface by the scenario's faults section (simulated "
        "sensor and servo faults, not a bus protocol model)");
  }
  if (laps > 1) {
    summary->approximations.push_back(
        "laps: " + std::to_string(laps) +
        " passes there and back; distance_m, velocity_mean and CoT count net progress along x, "
        "so they do not measure the walk (a soak run: read memory and tick times instead)");
  }
}

// Soak (issue 14 item 7): memory stays flat however long the walk. timeseries.csv is streamed
// as it is logged; the in-memory signals and the viewer's recording keep a bounded number of
// rows, their rates halving once kRecordingFullRateWindow_s is filled (docs/recording.md),
// except under a live view, which reads them by row count.
bool BoundedRecording(const RunRequest& request) { return !request.on_sample; }

RecorderOptions RecorderOptionsFor(const RunRequest& request, const sim::Terrain& terrain,
                                   double mass, double log_rate) {
  RecorderOptions options;
  for (const auto& seg : terrain.segments) {
    options.segments.push_back({seg.name, seg.x_begin, seg.x_end});
  }
  options.mass = mass;
  if (!request.out_dir.empty()) {
    options.csv_path = std::filesystem::path(request.out_dir) / "timeseries.csv";
  }
  if (BoundedRecording(request)) {
    options.max_rows = static_cast<std::size_t>(kRecordingFullRateWindow_s * log_rate);
  }
  return options;
}

// The run's fixed parts, as the loop's observers read them.
struct RunParts {
  const RunRequest& request;
  const sim::Terrain& terrain;
  const sim::SimulatedRobot& robot;
  const stack::Controller& controller;
  stack::FaultInjector& injector;
};

// What a run measures and logs while it walks, fed after every tick (OnTick).
struct RunLog {
  RunLog(const WeaverConfig& config, const RunRequest& request, const sim::Terrain& terrain,
         const sim::SimulatedRobot& robot)
      : recorder(
            RecorderOptionsFor(request, terrain, robot.world().mass(), config.runner.log_rate)),
        progress(request, terrain),
        recording(robot.world(), terrain, config.camera, kRecordingFrameRate,
                  BoundedRecording(request)
                      ? static_cast<std::size_t>(kRecordingFullRateWindow_s * kRecordingFrameRate)
                      : 0),
        diagnostics(terrain),
        power_terms(terrain.segments.size()),
        health(request.health_log.empty()
                   ? nullptr
                   : std::make_unique<LoopHealthLog>(request.health_log, request.health_period_s,
                                                     robot.control_period())),
        duty_factor(gait::DutyFactorOf(config.stack.gait.type)),
        dt(robot.control_period()),
        log_period(1.0 / config.runner.log_rate),
        x_start(robot.world().X_WB().translation().x()) {}

  Recorder recorder;  ///< rows at the log rate (timeseries.csv) and the metrics (23)-(24)
  Progress progress;
  RunRecorder recording;  ///< the viewer's recording (issue 15, docs/recording.md)
  /// Simulator diagnostics and power breakdown per segment (issue 9), in summary.json.
  sim::Diagnostics diagnostics;
  sim::PowerAccumulator power_terms;
  std::unique_ptr<LoopHealthLog> health;  ///< soak: memory and tick times per window (--health-log)
  LegVelocityCheck leg_check;             ///< the legs' velocity factor against the truth (vio)
  double duty_factor;                     ///< of the configured gait
  double dt;                              ///< control period [s]
  double log_period;                      ///< [s] between logged rows
  double next_log = 0.0;                  ///< robot time of the next logged row [s]
  double x_start;                         ///< the body's x at the start [m]
};

// The robot-time limit: --max-time, or the laps walked at the slowest acceptable speed plus a
// margin; and, under --health-log, the buffer the loop times its ticks into.
LoopOptions LoopOptionsFor(const RunRequest& request, const sim::Terrain& terrain,
                           const RunnerConfig& runner, LoopHealthLog* health) {
  LoopOptions options;
  options.max_time_s =
      request.max_time_s > 0.0
          ? request.max_time_s
          : request.laps * terrain.length() / runner.min_speed_for_timeout + runner.timeout_margin;
  if (health) options.tick_window = health->tick_window();
  return options;
}

// The simulator's diagnostics and power of the tick just stepped, per segment.
void MeasurePhysics(const RunParts& run, const Vec3& p_WB, RunLog* log) {
  const stack::ControllerTelemetry& tel = run.controller.telemetry();
  sim::DiagnosticsInput in;
  in.stance = tel.stance;
  in.f_stride = tel.adaptation.f_stride;
  in.duty_factor = log->duty_factor;
  in.nominal_speed = std::hypot(tel.twist.v_x, tel.twist.v_y);
  log->diagnostics.Update(run.robot.world(), in, log->dt);
  log->power_terms.Add(run.terrain.SegmentAt(p_WB.x()), run.robot.world().power(), log->dt);
}

// One logged row: the ground-truth view of the tick, with the contact figures so far.
void LogRow(const RunParts& run, const stack::Measurements& m, RunLog* log) {
  log->next_log += log->log_period;
  TickView view = ViewOf(run.robot, run.terrain, m, run.controller);
  const sim::SegmentDiagnostics& so_far = log->diagnostics.total();
  view.toe_strikes = so_far.toe_strikes;
  view.stumbles = so_far.stumbles;
  view.stance_slip_m = so_far.stance_slip_m;
  for (const sim::ServoOutput& servo : run.robot.world().servo_outputs()) {
    view.servos_at_limit += servo.limited ? 1 : 0;
  }
  log->recorder.Record(view, run.controller.data().walking);
}

// After every tick: measure, tell the injector where the body is, log at the log rate, sample
// the recording; false when a signal asks the loop to stop.
bool OnTick(const RunParts& run, const stack::Measurements& m, RunLog* log) {
  const Vec3 p = run.robot.world().X_WB().translation();
  MeasurePhysics(run, p, log);
  run.injector.SetCoursePosition(p.x());
  if (m.t >= log->next_log || run.controller.finished()) LogRow(run, m, log);
  log->recording.Sample(run.robot.world(), run.controller.evaluated_pose().p_WB,
                        run.controller.last_frame());
  if (run.request.on_sample) {
    run.request.on_sample(log->recording.recording(), log->recorder.series(), false);
  }
  if (const stack::VioFeed* feed = run.controller.vio_feed(); feed != nullptr) {
    log->leg_check.Tick(m.t, run.robot.world().X_WB(), feed->last_leg_velocity(),
                        feed->leg_velocities_queued());
  }
  log->progress.Show(m.t, p.x());
  if (log->health) log->health->Tick(m.t);
  return run.request.stop_signal == nullptr || *run.request.stop_signal == 0;
}

// After the loop: the health log's last window, the progress line's end, the last sample.
void EndLoop(const RunParts& run, RunLog* log) {
  if (log->health) log->health->Finish(run.robot.world().time());
  log->progress.End();
  if (run.request.on_sample) {
    run.request.on_sample(log->recording.recording(), log->recorder.series(), true);
  }
}

// Every output file is written atomically (temporary file + rename): a reader never sees half
// of one, and a failure names the path.
void WriteRunFiles(const RunRequest& request, const sim::Scenario& scenario,
                   const RunSummary& summary, RunLog* log) {
  const std::filesystem::path out = request.out_dir;
  log->recorder.Finish();  // timeseries.csv, streamed while the run logged
  WriteAtomically(out / "summary.json", ToJson(summary));
  WriteAtomically(out / "diagnostics.json", DiagnosticsJson(log->diagnostics));
  log->recording.SetRun(scenario.name, request.mode, request.seed, summary.approximations);
  log->recording.SetSignals(log->recorder.series());
  WriteAtomically(out / "recording.json", RecordingToJson(log->recording.recording()));
}

}  // namespace

std::optional<std::uint32_t> RunTerrainSeed(const RunRequest& request) {
  if (request.fixed_terrain) return std::nullopt;
  return static_cast<std::uint32_t>(request.seed);
}

RunSummary RunScenario(const WeaverConfig& config_in, const RunRequest& request) {
  const auto wall_start = WallClock::now();
  WeaverConfig config = config_in;
  const adaptation::AdaptationMode mode = ParseModeOrThrow(request.mode);
  config.stack.adaptation.mode = mode;
  const sim::Scenario scenario = sim::LoadScenario(request.scenario);
  const sim::Terrain terrain = sim::BuildTerrain(scenario, 0.01, RunTerrainSeed(request));
  const model::RobotModel model(config.stack.robot, config.camera);

  RunSummary summary = StartSummary(config, request, scenario);
  summary.terrain_seed = terrain.seed;
  summary.terrain_from_run_seed = terrain.seed_from_run;
  // The visual-inertial odometry sees in every mode.
  const bool needs_camera = NeedsCamera(mode) || config.stack.controller.runs_vio();
  sim::SimulatedRobot robot(model, config.sim, terrain, static_cast<std::uint64_t>(request.seed),
                            needs_camera || config.runner.perception_in_all_modes);
  CheckCamera(robot, needs_camera, &summary);
  stack::Controller controller(config.stack, model);
  const ScheduledFaults faults = ScheduleFaults(scenario, terrain);
  stack::FaultInjector injector(robot, faults.specs, model.camera_intrinsics().width,
                                model.camera_intrinsics().height, 3,
                                static_cast<std::uint64_t>(request.seed) + 0x5eedULL);
  // Soak (issue 14 item 7): --laps walks the course there and back (1: once).
  const std::vector<Vec2> path = navigation::LapWaypoints(terrain.waypoints, request.laps);
  controller.SetPath(path);
  AddFaultAndLapLabels(!faults.specs.empty(), request.laps, &summary);
  const std::unique_ptr<vio::OdometryLogWriter> vio_log =
      OpenVioLog(config, request.out_dir, &controller);
  controller.SetInitialPose(StartPose(robot.world()));

  // The loop, measured and logged after every tick.
  RunLog log(config, request, terrain, robot);
  const RunParts run{request, terrain, robot, controller, injector};
  const LoopOptions options = LoopOptionsFor(request, terrain, config.runner, log.health.get());
  const LoopResult loop = RunClosedLoop(
      injector, controller, options,
      [&](const stack::Measurements& m) { return OnTick(run, m, &log); },
      [&](const stack::StereoFrame& frame) {
        DumpFrame(request, frame);
        if (vio_log)
          vio_log->Truth(robot.world().time(), robot.world().X_WB().translation(),
                         robot.world().q_WB());
      });
  EndLoop(run, &log);

  // The summary, then the output files.
  SetOutcome(loop, robot, controller, terrain, path.back(),
             config.stack.path_follower.acceptance_radius, &summary);
  Summarise(robot, controller, log.recorder, log.x_start, &summary);
  AddLegVelocityCheck(log.leg_check.figures(), &summary.odometry.front_end);
  AddPhysics(log.diagnostics, log.power_terms, &summary);
  AddFaultSummary(controller, &injector.injections(), faults.segments, &summary);
  AddStoneSummary(robot.world(), &summary);
  summary.wall_time_s = std::chrono::duration<double>(WallClock::now() - wall_start).count();
  if (!request.out_dir.empty()) WriteRunFiles(request, scenario, summary, &log);
  return summary;
}

}  // namespace weaver::experiments
