#pragma once
/// timeseries.csv and summary.json of a run on a robot that has no ground truth: `weaver robot`
/// on the hardware, or on the simulator behind the emulator. Same columns and keys as
/// `weaver run` (recorder.h, run_summary.h), so the same tools read both; what a robot cannot
/// measure is replaced and labelled in the summary's approximations:
///
///  - pose, attitude and x along the course: the controller's own navigation estimate;
///  - speed: the finite difference of the estimated position over each log period;
///  - power, voltage, current: the backend's battery reading (stack::PowerSample); without one
///    the columns are 0 and CoT is null (NaN);
///  - the simulator-only columns (toe strikes, stumbles, stance slip, servos at the limit): 0.

#include <vector>

#include "weaver/experiments/metrics.h"
#include "weaver/experiments/recorder.h"
#include "weaver/experiments/run_summary.h"
#include "weaver/stack/controller.h"
#include "weaver/stack/measurements.h"

namespace weaver::experiments {

/// Logs one robot run from its measurements and controller data.
class EstimatedRunLog {
 public:
  /// `spans`: the course segments along x (the scenario's); rows at `log_rate` [Hz]; CoT with
  /// the robot's `mass` [kg].
  EstimatedRunLog(std::vector<SegmentSpan> spans, double log_rate, double mass);

  /// Records the tick just run (the loop's observer calls this).
  void Tick(const stack::Measurements& m, const stack::Controller& controller);

  /// The rows so far (timeseries.csv).
  const Timeseries& series() const { return recorder_.series(); }

  /// Fills time, distance, CoT, velocity, segment metrics, odometry source, faults and the
  /// labels of `summary` (identity and outcome are the caller's).
  void Summarise(const stack::Controller& controller, RunSummary* summary) const;

 private:
  std::vector<SegmentSpan> spans_;
  double log_period_;
  double mass_;
  Recorder recorder_;
  double next_log_ = 0.0;
  bool have_last_ = false;
  double last_t_ = 0.0;
  Vec3 last_p_ = Vec3::Zero();
  Vec3 start_p_ = Vec3::Zero();
  double time_s_ = 0.0;
  bool power_seen_ = false;
};

}  // namespace weaver::experiments
