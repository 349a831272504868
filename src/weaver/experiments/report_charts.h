#pragma once
/// What the experiment report's charts share (report.cc, slope_report.cc): number formatting,
/// the set colours, the legend and the mapping of data into a chart's plot area. Internal to
/// the experiments module.

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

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

}  // namespace weaver::experiments
