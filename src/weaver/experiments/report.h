#pragma once
/// Self-contained HTML report of an experiment (inline SVG, no network): Table 3/4-style
/// per-segment table, Figure 12/14-style CoT and adaptation parameters along the course (mean
/// and one-standard-deviation band per mode), Figure 13-style roll/pitch phase-plane ellipses.

#include <string>
#include <vector>

#include "weaver/experiments/ellipsoid_analysis.h"
#include "weaver/experiments/metrics.h"
#include "weaver/experiments/timeseries.h"

namespace weaver::experiments {

/// `s` with <, > and & escaped for HTML text.
std::string HtmlEscape(const std::string& s);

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

/// A link to one run's 3D replay page (`weaver view`), relative to the report.
struct ReportRunLink {
  std::string label;    ///< e.g. "combined seed 2"
  std::string href;     ///< e.g. "runs/combined-seed2/viewer.html"
  std::string outcome;  ///< finished / fell / timeout / failed
};

/// A rendered picture of the robot on one segment (PNG bytes).
struct ReportPicture {
  std::string segment;
  std::string caption;
  std::vector<unsigned char> png;
};

/// Ground height along the course, for the profile drawn under the along-course plots.
struct CourseProfile {
  std::vector<double> x;      ///< [m]
  std::vector<double> z_mid;  ///< height on the centre line y = 0 [m]
  std::vector<double> z_max;  ///< highest point across the course width [m]
};

struct ReportInput {
  std::string title;
  std::string experiment_json;  ///< the experiment.json text
  std::vector<SegmentSpan> segments;
  std::vector<ReportRun> runs;
  double mass = 10.3;  ///< [kg]
  ParameterRanges ranges;
  double bin_length = 0.2;                        ///< [m] along x for the along-course plots
  std::vector<std::string> notes;                 ///< approximations and caveats shown at the top
  std::vector<ReportRunLink> run_links;           ///< each run's viewer page
  std::vector<ReportPicture> pictures;            ///< the robot on each segment
  std::string pictures_note;                      ///< why there are none, or how they were made
  CourseProfile profile;                          ///< empty: no profile drawn
  std::string raw_json_href = "experiment.json";  ///< the raw results, linked not dumped
  /// The sec 3.2 analysis along a stance stroke per set (slope experiments; empty: not drawn)
  /// and what it was asked for.
  std::vector<StrokeAnalysis> strokes;
  StrokeRequest stroke_request;
  /// The leg the stroke figure shows (LF: up a ramp the front legs differ most between sets).
  LegId stroke_leg = LegId::kLeftFront;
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
/// Share of samples per bin whose column equals `value` (e.g. source == 2: the proprioceptive
/// branch of (19)), averaged over runs, in [0, 1].
BinnedSeries BinShare(const std::vector<const Timeseries*>& runs, const std::string& column,
                      double value, double x_end, double bin);

}  // namespace weaver::experiments
