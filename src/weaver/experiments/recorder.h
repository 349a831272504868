#pragma once
/// What a run records, defined once: a table of {name, getter} columns feeds both
/// timeseries.csv and the metric samples of (23)-(24), so the two can never drift apart.

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "weaver/common/angles.h"
#include "weaver/common/types.h"
#include "weaver/experiments/metrics.h"
#include "weaver/experiments/run_summary.h"
#include "weaver/experiments/timeseries.h"
#include "weaver/perception/exteroceptive.h"
#include "weaver/stack/controller.h"
#include "weaver/stack/measurements.h"

namespace weaver::experiments {

/// Everything a column may read at one logged tick. Ground truth (pose, speed, power) comes
/// from the robot's evaluation side, never from the controller's measurements.
struct TickView {
  double t = 0.0;                            ///< robot clock [s]
  Pose3 X_WB = Pose3::Identity();            ///< ground-truth body pose
  RollPitchYaw rpy_WB;                       ///< the same attitude [rad]
  double speed = 0.0;                        ///< ground-truth horizontal speed [m/s]
  double power = 0.0;                        ///< battery power U I [W]
  double voltage = 0.0;                      ///< [V]
  double current = 0.0;                      ///< [A]
  int segment = -1;                          ///< course segment under the body (-1 outside)
  const stack::Measurements* m = nullptr;    ///< this tick's measurements
  const stack::ControllerData* c = nullptr;  ///< this tick's controller data
  /// The pose judged against X_WB (stack::Controller::evaluated_pose); nullptr: c->pose.
  const estimation::PoseEstimate* estimate = nullptr;
  const perception::ExteroceptiveResult* frame = nullptr;  ///< last stereo frame's result
  /// Simulator diagnostics so far (sim/diagnostics.h): cumulative counts over the run.
  int toe_strikes = 0;
  int stumbles = 0;
  double stance_slip_m = 0.0;  ///< [m]
  int servos_at_limit = 0;     ///< servos with a saturated duty on this tick
};

/// One recorded quantity: its CSV name, how to read it, and where it goes in a MetricSample
/// (nullptr: timeseries only).
struct Column {
  const char* name;                  ///< header of timeseries.csv
  double (*get)(const TickView& v);  ///< value at one tick
  double MetricSample::*metric;      ///< the MetricSample field it also fills, or nullptr
};

/// Number of recorded columns.
inline constexpr std::size_t kNumColumns = 55;

/// The column table, in timeseries.csv order.
const std::array<Column, kNumColumns>& Columns();

/// Header names of the table.
std::vector<std::string> ColumnNames();

/// summary.json's fault map, generated from the controller's fault field list.
std::vector<std::pair<std::string, long>> FaultList(const stack::ControllerFaults& faults);

/// summary.json's "alignment" from the controller's configuration and counters.
AlignmentSummary AlignmentOf(const stack::Controller& controller);

/// Where a Recorder's rows go (soak, issue 14 item 7: memory flat over a long run).
struct RecorderOptions {
  /// When set, every row is streamed to this CSV file as it is recorded (CsvStreamWriter:
  /// `.NAME.partial` until Finish), so the whole series never has to stay in memory.
  std::filesystem::path csv_path;
  /// Rows kept in memory for series(): 0 keeps every row; otherwise at most this many, the
  /// in-memory rate halving whenever it is reached (RateHalver).
  std::size_t max_rows = 0;
  /// The course's segments and the robot's mass [kg], for the metrics (23)-(24) of the walking
  /// ticks (metrics(): running sums, so a long walk keeps no sample list).
  std::vector<SegmentSpan> segments;
  double mass = 1.0;
};

/// Collects rows at the log rate and metric samples while walking.
class Recorder {
 public:
  /// An empty recording with the table's header; opens options.csv_path's partial file (throws
  /// std::runtime_error naming it when it cannot).
  explicit Recorder(const RecorderOptions& options = {});
  /// Appends one row; while `walking`, also one MetricSample from the same values.
  void Record(const TickView& view, bool walking);
  /// Completes the streamed CSV file (renames it to csv_path); nothing without one.
  void Finish();
  /// The rows kept in memory: all of them, or every series_stride()-th with max_rows.
  const Timeseries& series() const { return series_; }
  /// Recorded rows per row of series() (1 unless max_rows was reached).
  std::size_t series_stride() const { return halver_.stride(); }
  /// The metrics of the walking ticks so far.
  const MetricAccumulator& metrics() const { return metrics_; }

 private:
  Timeseries series_;
  MetricAccumulator metrics_;
  std::vector<double> row_;
  RateHalver halver_;
  std::unique_ptr<CsvStreamWriter> csv_;
};

}  // namespace weaver::experiments
