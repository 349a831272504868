/// The `weaver` command-line program: a thin CLI11 front end over weaver::experiments.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "robot_command.h"
#include "simulated_plant.h"
#include "weaver/common/config.h"
#include "weaver/experiments/commands.h"
#include "weaver/experiments/view_command.h"  // viewer, mjcf, scenarios, --version (issue 15)
#include "weaver/experiments/vio_replay.h"
#include "weaver/hardware/commands.h"

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitFailure = 1;

}  // namespace

int main(int argc, char** argv) {
  namespace ex = weaver::experiments;
  CLI::App app{
      "weaver: autonomy and control stack of the Weaver hexapod (Bjelonic et al., JFR 2018),\n"
      "simulated in MuJoCo. Exit codes: 0 success, 1 runtime failure, 2 bad input."};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every subcommand");
  app.set_version_flag("--version", [] { return ex::VersionText(); });  // issue 15

  std::string config_path;
  auto* config = app.add_subcommand("config", "print the resolved configuration");
  config->add_option("--config", config_path, "YAML configuration file (complete, strict)");

  ex::RunOptions run;
  auto* run_cmd = app.add_subcommand("run", "one autonomous run along a course");
  run_cmd->add_option("--scenario", run.scenario, "built-in course (testbed, grass) or a file")
      ->required();
  run_cmd
      ->add_option("--mode", run.mode, "non-adaptive | exteroceptive | proprioceptive | combined")
      ->required();
  run_cmd->add_option("--seed", run.seed,
                      "random seed: draws the terrain relief and grass and the sensor noise");
  run_cmd->add_flag("--fixed-terrain", run.fixed_terrain,
                    "keep the scenario's own terrain; --seed then varies the sensor noise only");
  run_cmd->add_option("--config", run.config_path, "YAML configuration file");
  run_cmd->add_option("--out", run.out_dir, "output directory");
  run_cmd->add_option("--max-time", run.max_time_s, "simulated time limit [s] (0: automatic)");
  run_cmd->add_flag("!--no-progress", run.progress, "no progress line on stderr");
  run_cmd->add_option("--frames", run.frames_dir, "save every left camera image here (PNG)");
  run_cmd
      ->add_option("--laps", run.laps,
                   "walk the course this many times, turning round at each end (soak)")
      ->check(CLI::Range(1, 1000000));
  run_cmd->add_option("--health-log", run.health_log,
                      "write process memory and tick times per simulated minute here (JSON lines)");
  run_cmd->add_option("--set", run.overrides,
                      "override one config value, key.path=value (repeatable, strict)");
  // Viewer options (issue 15).
  ex::RunMediaOptions media;
  run_cmd->add_option("--video", media.video_path,
                      "chase-camera video of the run (.mp4/.gif/.webp)");
  run_cmd->add_option("--view", media.view_port, "serve the live viewer on 127.0.0.1:PORT")
      ->expected(0, 1)
      ->default_str("8080");
  run_cmd->add_option("--video-speed", media.video_speed, "video plays this many times faster")
      ->check(CLI::Range(1.0, 32.0));
  run_cmd->add_option("--view-linger", media.view_linger_s,
                      "with --view: keep serving this long after the run [s] (default: Ctrl-C)");

  // Viewer, MuJoCo export and listing commands (issue 15).
  ex::ViewOptions view;
  auto* view_cmd = app.add_subcommand("view", "self-contained 3D replay page of a run (HTML)");
  view_cmd->add_option("run_dir", view.run_dir, "run directory (with recording.json)")->required();
  view_cmd->add_option("--out", view.out, "HTML file (default RUN_DIR/viewer.html)");
  ex::MjcfOptions mjcf;
  auto* mjcf_cmd = app.add_subcommand("mjcf", "write the robot and a course as MJCF files");
  mjcf_cmd->add_option("--scenario", mjcf.scenario, "built-in course or a file")->required();
  mjcf_cmd->add_option("--config", mjcf.config_path, "YAML configuration file");
  mjcf_cmd->add_option("--out", mjcf.out_dir, "output directory")->required();
  auto* scenarios_cmd = app.add_subcommand("scenarios", "list the built-in courses");

  ex::ExperimentOptions exp;
  auto* exp_cmd = app.add_subcommand(
      "experiment",
      "a campaign of seeded runs per mode (or a manifest), on this machine or a Slurm cluster;\n"
      "tables and report");
  auto* exp_scenario =
      exp_cmd->add_option("--scenario", exp.scenario, "built-in course (testbed, grass) or a file");
  auto* exp_manifest = exp_cmd->add_option("--manifest", exp.manifest_path,
                                           "run the entries of this campaign manifest (JSON)");
  auto* exp_faults = exp_cmd->add_option(
      "--faults", exp.faults_path,
      "a fault campaign file (config/faults.yaml): every case x --runs seeds; fault table");
  auto* exp_collect = exp_cmd->add_option("--collect", exp.collect_dir,
                                          "aggregate the finished runs of a campaign directory");
  auto* exp_resume = exp_cmd->add_option("--resume", exp.resume_dir,
                                         "run only the failed and missing entries of a campaign");
  exp_cmd->add_option(
      "--modes", exp.modes,
      "all, or a comma-separated list of modes (default: all; none with --variant)");
  exp_cmd->add_option("--variant", exp.variants,
                      "NAME:key=value[,key=value...]: a set with these config overrides; key "
                      "'mode' picks its adaptation mode (repeatable)");
  exp_cmd->add_option("--runs", exp.runs, "runs per mode");
  exp_cmd->add_option("--baseline", exp.baseline,
                      "set (mode or variant) the reductions are computed against");
  exp_cmd->add_option("--jobs", exp.jobs, "runs in parallel (local backend)");
  exp_cmd->add_option("--seed", exp.seed,
                      "first seed; run i uses seed + i (its terrain draw and sensor noise)");
  exp_cmd->add_flag("--fixed-terrain", exp.fixed_terrain,
                    "every run on the scenario's own terrain; seeds vary the sensor noise only");
  exp_cmd->add_option("--config", exp.config_path, "YAML configuration file");
  exp_cmd->add_option("--set", exp.overrides, "override a config value for every run, key=value");
  auto* exp_out = exp_cmd->add_option("--out", exp.out_dir, "output directory");
  exp_cmd->add_option("--max-time", exp.max_time_s, "simulated time limit per run [s]");
  exp_cmd->add_option("--backend", exp.backend, "local (process pool) | slurm (sbatch job array)");
  exp_cmd->add_option("--slurm-partition", exp.slurm.partition, "sbatch --partition");
  exp_cmd->add_option("--slurm-time", exp.slurm.time, "sbatch --time per run (e.g. 0:30:00)");
  exp_cmd->add_option("--slurm-mem", exp.slurm.mem_mb, "sbatch --mem per run [MB]");
  exp_cmd->add_option("--slurm-cpus", exp.slurm.cpus_per_task, "sbatch --cpus-per-task");
  exp_cmd->add_option("--slurm-throttle", exp.slurm.throttle,
                      "at most this many array tasks at once (0: no limit)");
  exp_cmd->add_option("--sbatch", exp.slurm.sbatch, "the sbatch program");
  exp_scenario->excludes(exp_manifest)->excludes(exp_collect)->excludes(exp_resume);
  exp_manifest->excludes(exp_collect)->excludes(exp_resume)->excludes(exp_faults);
  exp_faults->excludes(exp_scenario)->excludes(exp_collect)->excludes(exp_resume);
  exp_collect->excludes(exp_resume);
  exp_cmd->callback([&] {
    if (exp.collect_dir.empty() && exp.resume_dir.empty()) {
      if (exp_scenario->count() == 0 && exp_manifest->count() == 0 && exp_faults->count() == 0)
        throw CLI::ValidationError(
            "experiment", "one of --scenario, --manifest, --faults, --collect, --resume is needed");
      if (exp_out->count() == 0) throw CLI::RequiredError("--out");
    }
  });

  ex::TerrainOptions terrain;
  auto* terrain_cmd =
      app.add_subcommand("terrain", "exteroceptive perception along a course (scripted poses)");
  terrain_cmd->add_option("--scenario", terrain.scenario, "course")->required();
  terrain_cmd->add_option("--config", terrain.config_path, "YAML configuration file");
  terrain_cmd->add_option("--out", terrain.out_dir, "output directory");

  ex::CalibrateOptions calibrate;
  auto* calibrate_cmd =
      app.add_subcommand("calibrate", "fit the adaptation polynomials (20)-(22) to tuples");
  calibrate_cmd->add_option("--data", calibrate.data_path, "CSV of calibration tuples")->required();
  calibrate_cmd->add_option("--out", calibrate.out_path, "YAML file for the coefficients")
      ->required();

  ex::VioReplayOptions replay;
  auto* replay_cmd = app.add_subcommand(
      "vio-replay", "run a recorded odometry log (runner.vio_log) through the odometry again");
  replay_cmd->add_option("log", replay.log_dir, "the run's vio_log directory")->required();
  replay_cmd->add_option("--config", replay.config_path,
                         "YAML configuration (default: the run's config.yaml beside the log)");
  replay_cmd->add_option("--set", replay.overrides,
                         "override one config value, key.path=value (repeatable, strict)");
  replay_cmd->add_option("--out", replay.out_dir, "write frames.csv and replay.json here");
  replay_cmd->add_flag("--json", replay.json, "print replay.json instead of the table");

  ex::BenchOptions bench;
  auto* bench_cmd = app.add_subcommand("bench", "performance figures");
  bench_cmd->add_flag("--json", bench.json, "machine-readable output");
  bench_cmd->add_option("--seconds", bench.seconds, "measuring time per figure [s]");
  bench_cmd->add_option("--set", bench.overrides,
                        "override one config value of the benchmarked stack, key.path=value "
                        "(repeatable, strict; the odometry is vio unless set)");

  weaver::apps::RobotOptions robot;
  auto* robot_cmd = app.add_subcommand(
      "robot", "the controller on the real Weaver (two Dynamixel buses, the 3DM-GX3-25 IMU)");
  robot_cmd->add_option("--bus0", robot.bus0, "serial device of legs 1-3")->required();
  robot_cmd->add_option("--bus1", robot.bus1, "serial device of legs 4-6")->required();
  robot_cmd->add_option("--imu", robot.imu, "serial device of the IMU")->required();
  robot_cmd->add_option("--left-camera", robot.left_camera, "OpenCV capture source (left)");
  robot_cmd->add_option("--right-camera", robot.right_camera, "OpenCV capture source (right)");
  robot_cmd->add_option("--scenario", robot.scenario, "course whose waypoints are the path");
  robot_cmd->add_option("--mode", robot.mode,
                        "non-adaptive | proprioceptive | exteroceptive | combined (cameras)");
  robot_cmd->add_option("--config", robot.config_path, "YAML configuration file");
  robot_cmd->add_option("--hardware", robot.hardware_config, "hardware (wiring) YAML file");
  robot_cmd->add_option("--set", robot.overrides, "override one config value, key.path=value");
  robot_cmd->add_option("--out", robot.out_dir,
                        "output directory (summary.json, timeseries.csv, robot.json, config.yaml)");
  robot_cmd->add_option("--max-time", robot.max_time_s, "stop after this robot time [s]");
  robot_cmd->add_flag("--dry-run", robot.dry_run, "check every device; torque stays off");

  const auto hardware = weaver::hardware::RegisterCommands(app, weaver::apps::MakeSimulatedPlant);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    if (*config) return ex::ConfigCommand(config_path);
    if (*run_cmd) return ex::RunWithMedia(run, media);  // issue 15: RunCommand + video / live
    if (*view_cmd) return ex::ViewCommand(view);
    if (*mjcf_cmd) return ex::MjcfCommand(mjcf);
    if (*scenarios_cmd) return ex::ScenariosCommand();
    if (*exp_cmd) return ex::ExperimentCommand(exp);
    if (*terrain_cmd) return ex::TerrainCommand(terrain);
    if (*calibrate_cmd) return ex::CalibrateCommand(calibrate);
    if (*bench_cmd) return ex::BenchCommand(bench);
    if (*replay_cmd) return ex::VioReplayCommand(replay);
    if (*robot_cmd) return weaver::apps::RobotCommand(robot);
    if (int code = 0; hardware->Run(&code)) return code;
  } catch (const weaver::ConfigError& e) {
    std::fprintf(stderr, "weaver: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "weaver: error: %s\n", e.what());
    return kExitFailure;
  }
  return kExitBadInput;
}
