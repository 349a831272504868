#pragma once
/// The experiment report's charts (inline SVG) and what they share (report.cc,
/// slope_report.cc, odometry_report.cc): number formatting, the set colours, the legend, the
/// mapping of data into a chart's plot area, and the charts along the course. Internal to the
/// experiments module.

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "weaver/experiments/report.h"

namespace weaver::experiments {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
/// One colour per set, in the experiment's order (cycled).
inline const std::vector<std::string> kColors = {"#222222", "#1f77b4", "#d62728",
                                                 "#2ca02c", "#9467bd", "#ff7f0e"};

/// `v` with `digits` decimals, or an en dash where it is not finite (HTML).
inline std::string Fmt(double v, int digits = 2) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

/// A chart's size and margins [px] and the data ranges it maps into its plot area.
struct PlotArea {
  double W, H, L, R, T, B;
  double x_lo, x_hi, y_lo, y_hi;
  double px(double x) const { return L + (W - L - R) * (x - x_lo) / (x_hi - x_lo); }
  double py(double y) const { return H - B - (H - T - B) * (y - y_lo) / (y_hi - y_lo); }
};

/// A line of coloured set names (HTML).
std::string Legend(const std::vector<std::string>& modes);

/// One line of a chart along the course: binned mean, optionally with its one-sigma band.
struct Series {
  std::string name;
  std::string color;
  BinnedSeries data;
  bool band = false;
  std::string dash;  ///< SVG stroke-dasharray; empty: solid
};

/// A line chart along the course with optional one-sigma bands and segment boundaries (SVG).
std::string LineChart(const std::string& title, const std::string& y_label,
                      const std::vector<Series>& series, const std::vector<SegmentSpan>& segs,
                      double x_end);

/// Phase-plane chart of one angle (Figure 13): one-sigma ellipse per mode and segment (SVG).
std::string EllipseChart(const std::string& title, const std::string& angle,
                         const std::string& rate, const std::vector<std::string>& modes,
                         const std::map<std::string, std::vector<const Timeseries*>>& by_mode,
                         const std::vector<SegmentSpan>& segs);

/// The course's height along x (centre line and highest point across the width), on the same
/// x axis as LineChart (SVG).
std::string ProfileChart(const CourseProfile& p, const std::vector<SegmentSpan>& segs,
                         double x_end);

}  // namespace weaver::experiments
