#pragma once
/// Self-contained HTML report of an experiment (inline SVG, no network): Table 3/4-style
/// per-segment table, Figure 12/14-style CoT and adaptation parameters along the course (mean
/// and one-standard-deviation band per mode), Figure 13-style roll/pitch phase-plane ellipses.

#include <string>
#include <vector>

#include "weaver/experiments/metrics.h"
#include "weaver/experiments/timeseries.h"

namespace weaver::experiments {

struct ReportRun {
  std::string mode;
  int seed = 0;
  bool finished = false;
  Timeseries series;  ///< needs columns t, x, power, roll, pitch, roll_rate, pitch_rate,
                      ///< c_virt, f_stride, h_stride
};

/// Table 2 ranges, to show adaptation parameters in percent of their range (Figure 12b).
struct ParameterRanges {
  double c_min = 0.75e3, c_max = 70.34e3;
  double f_min = 0.6, f_max = 1.1;
  double h_min = 0.0231, h_max = 0.1318;
};

struct ReportInput {
  std::string title;
  std::string experiment_json;  ///< the experiment.json text
  std::vector<SegmentSpan> segments;
  std::vector<ReportRun> runs;
  double mass = 10.3;  ///< [kg]
  ParameterRanges ranges;
  double bin_length = 0.2;         ///< [m] along x for the along-course plots
  std::vector<std::string> notes;  ///< approximations and caveats shown at the top
};

std::string BuildReportHtml(const ReportInput& input);

/// Mean and standard deviation over runs of a per-bin quantity along x (exposed for tests).
struct BinnedSeries {
  std::vector<double> x;     ///< bin centres [m]
  std::vector<double> mean;  ///< NaN where no run had data
  std::vector<double> std;
};
/// CoT (23) per bin: mean power in the bin / (m g dx/dt over the bin), averaged over runs.
BinnedSeries BinCot(const std::vector<const Timeseries*>& runs, double x_end, double bin,
                    double mass);
/// Mean of a column per bin, averaged over runs, optionally mapped to percent of [lo, hi].
BinnedSeries BinColumn(const std::vector<const Timeseries*>& runs, const std::string& column,
                       double x_end, double bin, double lo, double hi, bool percent);

}  // namespace weaver::experiments
