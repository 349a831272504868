#include "weaver/experiments/closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace weaver::experiments {

namespace {

using Clock = std::chrono::steady_clock;

double Micros(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

/// Reserves the timing buffers, hooks the stage timer and starts the robot at the standing
/// goals; returns the control period [s].
double StartLoop(stack::RobotInterface& robot, stack::Controller& controller,
                 const LoopOptions& options, stack::StageTimes* stages, LoopResult& result) {
  if (options.time_ticks) {
    result.tick_us.reserve(options.reserve_ticks);
    result.frame_after_tick.reserve(options.reserve_ticks);
  }
  if (options.time_stages) {
    result.stage_us.reserve(options.reserve_ticks);
    controller.set_stage_timer(stages);
  }
  const double dt = robot.control_period();
  stack::JointCommands stand;
  stand.q_goal = controller.standing_goals();
  robot.Start(stand);
  return dt;
}

/// Records this tick's Update time and stage times, each only while its reserved buffer has
/// room, so that the tick never allocates.
void RecordTickTimes(const LoopOptions& options, const stack::StageTimes& stages,
                     Clock::time_point t0, Clock::time_point t1, LoopResult& result) {
  if (options.time_ticks && result.tick_us.size() < result.tick_us.capacity()) {
    result.tick_us.push_back(Micros(t0, t1));
  }
  if (options.time_stages && result.stage_us.size() < result.stage_us.capacity()) {
    result.stage_us.push_back(stages);
  }
  std::vector<double>* window = options.tick_window;
  if (window != nullptr && window->size() < window->capacity()) {
    window->push_back(Micros(t0, t1));
  }
}

/// Unhooks the stage timer and stops the robot.
void StopLoop(stack::RobotInterface& robot, stack::Controller& controller,
              const LoopOptions& options) {
  if (options.time_stages) controller.set_stage_timer(nullptr);
  robot.Stop();
}

}  // namespace

LoopResult RunClosedLoop(stack::RobotInterface& robot, stack::Controller& controller,
                         const LoopOptions& options, const TickObserver& on_tick,
                         const FrameObserver& on_frame) {
  LoopResult result;
  stack::StageTimes stages{};
  const double dt = StartLoop(robot, controller, options, &stages, result);
  stack::Measurements m;
  stack::StereoFrame frame;
  while (true) {
    if (robot.WaitForTick() == stack::RobotStatus::kStopped) {
      result.end = LoopEnd::kStopped;
      break;
    }
    robot.Read(&m);
    const auto t0 = Clock::now();
    const stack::ControllerStatus status = controller.Update(m, dt);
    const auto t1 = Clock::now();
    RecordTickTimes(options, stages, t0, t1, result);
    if (status == stack::ControllerStatus::kRejected) ++result.rejected_ticks;
    robot.Write(controller.commands());
    // The goals are out first; then a camera frame of this period, with this tick's pose, so
    // that camera work (milliseconds) never delays a tick nor leaves it a cold cache. Its r_e
    // and h_e reach the map for the next tick.
    if (robot.ReadStereo(&frame)) {
      const auto f0 = Clock::now();
      controller.ProcessStereoFrame(frame);
      result.stereo_frame_s += 1e-6 * Micros(f0, Clock::now());
      ++result.frames;
      if (result.frame_after_tick.size() < result.frame_after_tick.capacity()) {
        result.frame_after_tick.push_back(result.ticks);
      }
      if (on_frame) on_frame(frame);
    }
    ++result.ticks;
    const bool finished = controller.finished();
    const bool keep = on_tick ? on_tick(m) : true;
    if (finished) {
      result.end = LoopEnd::kFinished;
      break;
    }
    if (controller.stopped()) {
      result.end = LoopEnd::kSafeStop;
      break;
    }
    if (!keep) {
      result.end = LoopEnd::kObserver;
      break;
    }
    if (m.t >= options.max_time_s) {
      result.end = LoopEnd::kTimeout;
      break;
    }
  }
  StopLoop(robot, controller, options);
  return result;
}

double Percentile(std::vector<double> samples, double p) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const double rank =
      std::ceil(std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(samples.size()));
  const auto i = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return samples[std::min(i, samples.size() - 1)];
}

TickSplit SplitTicksByFrames(const std::vector<double>& tick_us,
                             const std::vector<std::uint64_t>& frame_after_tick, int n) {
  std::vector<bool> after(tick_us.size(), false);
  for (const std::uint64_t f : frame_after_tick) {
    for (std::uint64_t k = f + 1; k <= f + static_cast<std::uint64_t>(std::max(n, 0)); ++k) {
      if (k < after.size()) after[k] = true;
    }
  }
  TickSplit split;
  for (std::size_t i = 0; i < tick_us.size(); ++i) {
    (after[i] ? split.after_frame : split.between_frames).push_back(tick_us[i]);
  }
  return split;
}

ProcessMemory ParseProcessStatus(const std::string& status_text) {
  ProcessMemory m;
  std::istringstream in(status_text);
  std::string line;
  while (std::getline(in, line)) {
    const auto value_mb = [&line](std::size_t key_length) {
      return std::strtod(line.c_str() + key_length, nullptr) / 1024.0;  // kB -> MB
    };
    if (line.rfind("VmRSS:", 0) == 0) m.rss_mb = value_mb(6);
    if (line.rfind("VmHWM:", 0) == 0) m.peak_rss_mb = value_mb(6);
  }
  return m;
}

ProcessMemory ReadProcessMemory() {
  std::ifstream in("/proc/self/status");
  std::stringstream text;
  text << in.rdbuf();
  return ParseProcessStatus(text.str());
}

LoopHealthLog::LoopHealthLog(const std::string& path, double period_s, double control_period_s)
    : period_s_(period_s), next_t_(period_s), start_(Clock::now()) {
  if (!(period_s > 0.0) || !(control_period_s > 0.0)) {
    throw std::invalid_argument("LoopHealthLog: period " + std::to_string(period_s) +
                                " s and control period " + std::to_string(control_period_s) +
                                " s must be > 0");
  }
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) throw std::runtime_error("cannot write " + path);
  // Room for one window of ticks and a margin (a window may end a few ticks late).
  ticks_us_.reserve(static_cast<std::size_t>(std::ceil(period_s / control_period_s)) + 16);
}

LoopHealthLog::~LoopHealthLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void LoopHealthLog::Tick(double t) {
  if (t + 1e-9 < next_t_) return;
  while (next_t_ <= t + 1e-9) next_t_ += period_s_;
  Write(t);
}

void LoopHealthLog::Finish(double t) {
  if (!ticks_us_.empty()) Write(t);
}

void LoopHealthLog::Write(double t) {
  const ProcessMemory mem = ReadProcessMemory();
  const double wall = std::chrono::duration<double>(Clock::now() - start_).count();
  const double max_us =
      ticks_us_.empty() ? 0.0 : *std::max_element(ticks_us_.begin(), ticks_us_.end());
  std::fprintf(file_,
               "{\"t\": %.3f, \"wall_s\": %.3f, \"rss_mb\": %.2f, \"peak_rss_mb\": %.2f, "
               "\"ticks\": %zu, \"tick_p50_us\": %.2f, \"tick_p99_us\": %.2f, "
               "\"tick_max_us\": %.2f}\n",
               t, wall, mem.rss_mb, mem.peak_rss_mb, ticks_us_.size(), Percentile(ticks_us_, 50),
               Percentile(ticks_us_, 99), max_us);
  std::fflush(file_);
  ticks_us_.clear();
}

}  // namespace weaver::experiments
