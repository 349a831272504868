#pragma once
/// The closed loop of Figure 4 against any robot behind stack::RobotInterface (the simulator
/// now, the Dynamixel hardware next): `run`, `bench` and the tests drive it the same way.
///
///   robot.Start(standing goals)
///   per tick: robot.WaitForTick() -> robot.Read(m) -> controller.Update(m, dt) ->
///             robot.Write(controller.commands()) -> [robot.ReadStereo(frame) ->
///             controller.ProcessStereoFrame(frame)] -> observer
///   robot.Stop()

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "weaver/stack/controller.h"
#include "weaver/stack/robot_interface.h"

namespace weaver::experiments {

/// Why the loop ended.
enum class LoopEnd {
  kFinished,  ///< the controller reached the last waypoint
  kStopped,   ///< the robot stopped (simulator: fell or diverged; hardware: watchdog)
  kTimeout,   ///< robot clock reached max_time_s
  kObserver,  ///< the observer asked to stop
  kSafeStop,  ///< the controller's safe stop sat the robot down and turned torque off
};

/// Settings of one loop.
struct LoopOptions {
  double max_time_s = 1e9;  ///< stop when the robot clock reaches this [s]
  /// Measure the wall time of every Controller::Update (and of every stereo frame in the
  /// controller); the samples are reserved up front for this many ticks.
  bool time_ticks = false;
  std::size_t reserve_ticks = 0;  ///< capacity of tick_us (no allocation inside the loop)
  /// Also time every stage of every Update (Controller::set_stage_timer) into stage_us, reserved
  /// like tick_us. The stage clocks add to the Update's own time, so a benchmark times stages
  /// and whole ticks in separate walks.
  bool time_stages = false;
  /// When set, the wall time of every Update [us] is also appended here while it has spare
  /// capacity: the caller reserves it and empties it window by window (LoopHealthLog).
  std::vector<double>* tick_window = nullptr;
};

/// What the loop measured.
struct LoopResult {
  LoopEnd end = LoopEnd::kTimeout;          ///< why the loop ended
  std::uint64_t ticks = 0;                  ///< control ticks run
  std::uint64_t frames = 0;                 ///< stereo frames handed to the controller
  std::uint64_t rejected_ticks = 0;         ///< ticks the controller rejected (goals held)
  std::vector<double> tick_us;              ///< wall time of each Update [us] (time_ticks)
  std::vector<stack::StageTimes> stage_us;  ///< each Update's stage times [us] (time_stages)
  /// Index (into tick_us) of each tick that a stereo frame followed (time_ticks).
  std::vector<std::uint64_t> frame_after_tick;
  double stereo_frame_s = 0.0;  ///< total wall time in ProcessStereoFrame [s]
};

/// Called after each tick with the measurements of the tick; the controller's data and the
/// robot's own state are current. Returning false ends the loop (LoopEnd::kObserver).
using TickObserver = std::function<bool(const stack::Measurements& m)>;
/// Called after each stereo frame the controller processed.
using FrameObserver = std::function<void(const stack::StereoFrame& frame)>;

/// Runs the loop until the controller finishes, the robot stops, max_time_s or the observer
/// ends it. Starts the robot in the controller's standing goals; stops it at the end.
LoopResult RunClosedLoop(stack::RobotInterface& robot, stack::Controller& controller,
                         const LoopOptions& options, const TickObserver& on_tick = {},
                         const FrameObserver& on_frame = {});

/// p-th percentile (0..100, nearest rank) of `samples` (copied); 0 for none.
double Percentile(std::vector<double> samples, double p);

/// Tick samples split by where they fall against the stereo frames.
struct TickSplit {
  std::vector<double> after_frame;     ///< the `n` ticks that follow each frame
  std::vector<double> between_frames;  ///< every other tick
};
/// Splits `tick_us` (one sample per tick, by index) into the `n` ticks after each entry of
/// `frame_after_tick` (LoopResult::frame_after_tick) and the rest.
TickSplit SplitTicksByFrames(const std::vector<double>& tick_us,
                             const std::vector<std::uint64_t>& frame_after_tick, int n);

/// Resident memory of this process (Linux /proc/self/status; zeros where it cannot be read).
struct ProcessMemory {
  double rss_mb = 0.0;       ///< VmRSS: resident now [MB = 2^20 bytes]
  double peak_rss_mb = 0.0;  ///< VmHWM: the highest resident so far [MB]
};
/// Reads ProcessMemory now.
ProcessMemory ReadProcessMemory();
/// Parses the VmRSS and VmHWM lines of a /proc/PID/status text (kB) into MB.
ProcessMemory ParseProcessStatus(const std::string& status_text);

/// A long run's health, window by window of robot time (`weaver run --health-log`,
/// scripts/soak): one JSON line per window, written and flushed when the window ends,
///   {"t": robot clock at its end [s], "wall_s": since the log opened [s], "rss_mb",
///    "peak_rss_mb", "ticks": ticks timed in it, "tick_p50_us", "tick_p99_us", "tick_max_us"}
/// The tick times come from LoopOptions::tick_window; the window's buffer is reserved here for
/// one window of ticks, so the loop never allocates.
class LoopHealthLog {
 public:
  /// Opens (truncates) `path`. `period_s` [s] > 0: window length in robot time;
  /// `control_period_s` [s] > 0 sizes the tick buffer. Throws std::runtime_error naming the
  /// path when it cannot be written, std::invalid_argument for a non-positive period.
  LoopHealthLog(const std::string& path, double period_s, double control_period_s);
  ~LoopHealthLog();
  LoopHealthLog(const LoopHealthLog&) = delete;
  LoopHealthLog& operator=(const LoopHealthLog&) = delete;

  /// The buffer to give LoopOptions::tick_window.
  std::vector<double>* tick_window() { return &ticks_us_; }
  /// Call after each tick with the robot clock [s]: writes a line at the end of each window.
  void Tick(double t);
  /// Writes the last, partial window (if it timed any tick).
  void Finish(double t);

 private:
  void Write(double t);

  std::FILE* file_ = nullptr;
  double period_s_;
  double next_t_;
  std::vector<double> ticks_us_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace weaver::experiments
