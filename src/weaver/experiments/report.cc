#include "weaver/experiments/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>

#include "weaver/common/angles.h"
#include "weaver/experiments/recording.h"  // EncodeBase64

namespace weaver::experiments {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const std::vector<std::string> kColors = {"#222222", "#1f77b4", "#d62728",
                                          "#2ca02c", "#9467bd", "#ff7f0e"};

std::string Fmt(double v, int digits = 2) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

/// Per-run, per-bin accumulation of a quantity along x.
template <class PerBin>
BinnedSeries Bin(const std::vector<const Timeseries*>& runs, double x_end, double bin,
                 PerBin per_bin) {
  const int n = std::max(1, static_cast<int>(std::ceil(x_end / bin)));
  std::vector<std::vector<double>> values(static_cast<std::size_t>(n));
  for (const Timeseries* ts : runs) {
    const auto& x = ts->Column("x");
    for (int b = 0; b < n; ++b) {
      const double lo = b * bin, hi = lo + bin;
      std::size_t first = x.size(), last = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        if (x[i] >= lo && x[i] < hi) {
          first = std::min(first, i);
          last = std::max(last, i);
        }
      }
      if (first >= x.size() || last <= first) continue;
      const double v = per_bin(*ts, first, last);
      if (std::isfinite(v)) values[static_cast<std::size_t>(b)].push_back(v);
    }
  }
  BinnedSeries out;
  for (int b = 0; b < n; ++b) {
    out.x.push_back((b + 0.5) * bin);
    const MeanStd m = ComputeMeanStd(values[static_cast<std::size_t>(b)]);
    out.mean.push_back(m.count ? m.mean : kNaN);
    out.std.push_back(m.count ? m.std : kNaN);
  }
  return out;
}

struct Series {
  std::string name;
  std::string color;
  BinnedSeries data;
  bool band = false;
  std::string dash;
};

/// A chart's size and margins [px] and the data ranges it maps into its plot area.
struct PlotArea {
  double W, H, L, R, T, B;
  double x_lo, x_hi, y_lo, y_hi;
  double px(double x) const { return L + (W - L - R) * (x - x_lo) / (x_hi - x_lo); }
  double py(double y) const { return H - B - (H - T - B) * (y - y_lo) / (y_hi - y_lo); }
};

/// The top of a line chart's y axis: the largest mean (plus one sigma where banded) plus 10 %,
/// or 1 where nothing is positive.
double LineChartYMax(const std::vector<Series>& series) {
  double y_max = 0.0;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.data.mean.size(); ++i) {
      const double v =
          s.data.mean[i] + (s.band && std::isfinite(s.data.std[i]) ? s.data.std[i] : 0);
      if (std::isfinite(v)) y_max = std::max(y_max, v);
    }
  }
  return y_max > 0 ? y_max * 1.1 : 1.0;
}

/// A dashed line at each segment's start and its name above the plot.
std::string SegmentMarks(const PlotArea& a, const std::vector<SegmentSpan>& segs) {
  std::string svg;
  for (const auto& s : segs) {
    svg += "<line x1='" + Fmt(a.px(s.x_begin), 1) + "' y1='" + Fmt(a.T, 0) + "' x2='" +
           Fmt(a.px(s.x_begin), 1) + "' y2='" + Fmt(a.H - a.B, 0) +
           "' stroke='#bbb' stroke-dasharray='3,3'/>";
    svg += "<text x='" + Fmt(a.px(0.5 * (s.x_begin + s.x_end)), 1) + "' y='" + Fmt(a.T - 3, 0) +
           "' text-anchor='middle' fill='#777'>" + HtmlEscape(s.name) + "</text>";
  }
  return svg;
}

/// A line chart's axes, ticks (five on y, one per metre on x) and axis labels.
std::string LineChartAxes(const PlotArea& a, const std::string& y_label) {
  const double W = a.W, H = a.H, L = a.L, R = a.R, T = a.T, B = a.B, y_max = a.y_hi;
  std::string svg;
  svg += "<line x1='" + Fmt(L, 0) + "' y1='" + Fmt(H - B, 0) + "' x2='" + Fmt(W - R, 0) + "' y2='" +
         Fmt(H - B, 0) + "' stroke='black'/>";
  svg += "<line x1='" + Fmt(L, 0) + "' y1='" + Fmt(T, 0) + "' x2='" + Fmt(L, 0) + "' y2='" +
         Fmt(H - B, 0) + "' stroke='black'/>";
  for (int i = 0; i <= 5; ++i) {
    const double y = y_max * i / 5;
    svg += "<text x='" + Fmt(L - 5, 0) + "' y='" + Fmt(a.py(y) + 4, 1) + "' text-anchor='end'>" +
           Fmt(y, y_max < 10 ? 2 : 0) + "</text>";
  }
  for (double x = 0; x <= a.x_hi + 1e-9; x += 1.0) {
    svg += "<text x='" + Fmt(a.px(x), 1) + "' y='" + Fmt(H - B + 14, 0) +
           "' text-anchor='middle'>" + Fmt(x, 0) + "</text>";
  }
  svg += "<text x='" + Fmt(W / 2, 0) + "' y='" + Fmt(H - 6, 0) +
         "' text-anchor='middle'>x along the course [m]</text>";
  svg += "<text x='14' y='" + Fmt(H / 2, 0) + "' transform='rotate(-90 14 " + Fmt(H / 2, 0) +
         ")' text-anchor='middle'>" + HtmlEscape(y_label) + "</text>";
  return svg;
}

/// The one-sigma band of a series: upper edge left to right, lower edge (clamped at 0) back.
std::string SeriesBand(const PlotArea& a, const Series& s) {
  const auto& d = s.data;
  std::string upper, lower;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    if (!std::isfinite(d.mean[i]) || !std::isfinite(d.std[i])) continue;
    upper += Fmt(a.px(d.x[i]), 1) + "," + Fmt(a.py(d.mean[i] + d.std[i]), 1) + " ";
  }
  for (std::size_t k = d.x.size(); k-- > 0;) {
    if (!std::isfinite(d.mean[k]) || !std::isfinite(d.std[k])) continue;
    lower += Fmt(a.px(d.x[k]), 1) + "," + Fmt(a.py(std::max(0.0, d.mean[k] - d.std[k])), 1) + " ";
  }
  return "<polygon points='" + upper + lower + "' fill='" + s.color +
         "' fill-opacity='0.18' stroke='none'/>";
}

/// The mean line of a series, lifting the pen over non-finite bins.
std::string SeriesLine(const PlotArea& a, const Series& s) {
  const auto& d = s.data;
  std::string path;
  bool pen_down = false;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    if (!std::isfinite(d.mean[i])) {
      pen_down = false;
      continue;
    }
    path += (pen_down ? "L" : "M") + Fmt(a.px(d.x[i]), 1) + "," + Fmt(a.py(d.mean[i]), 1) + " ";
    pen_down = true;
  }
  return "<path d='" + path + "' fill='none' stroke='" + s.color + "' stroke-width='1.6'" +
         (s.dash.empty() ? "" : " stroke-dasharray='" + s.dash + "'") + "/>";
}

/// The `index`-th legend line (top right, one row per series).
std::string LegendEntry(const PlotArea& a, const Series& s, int index) {
  const double lx = a.W - a.R - 190, ly = a.T + 14 + 14 * index;
  std::string svg = "<line x1='" + Fmt(lx, 0) + "' y1='" + Fmt(ly - 4, 0) + "' x2='" +
                    Fmt(lx + 20, 0) + "' y2='" + Fmt(ly - 4, 0) + "' stroke='" + s.color +
                    "' stroke-width='2'" +
                    (s.dash.empty() ? "" : " stroke-dasharray='" + s.dash + "'") + "/>";
  svg +=
      "<text x='" + Fmt(lx + 26, 0) + "' y='" + Fmt(ly, 0) + "'>" + HtmlEscape(s.name) + "</text>";
  return svg;
}

/// A line chart along the course with optional one-sigma bands and segment boundaries.
std::string LineChart(const std::string& title, const std::string& y_label,
                      const std::vector<Series>& series, const std::vector<SegmentSpan>& segs,
                      double x_end) {
  const PlotArea a{860, 260, 60, 20, 30, 40, 0.0, x_end, 0.0, LineChartYMax(series)};
  std::string svg = "<svg xmlns='http://www.w3.org/2000/svg' width='" + Fmt(a.W, 0) + "' height='" +
                    Fmt(a.H, 0) + "' font-family='sans-serif' font-size='11'>";
  svg += "<text x='" + Fmt(a.W / 2, 0) + "' y='16' text-anchor='middle' font-size='13'>" +
         HtmlEscape(title) + "</text>";
  svg += SegmentMarks(a, segs);
  svg += LineChartAxes(a, y_label);
  int legend = 0;
  for (const auto& s : series) {
    if (s.band) svg += SeriesBand(a, s);
    svg += SeriesLine(a, s);
    svg += LegendEntry(a, s, legend++);
  }
  return svg + "</svg>";
}

/// Mean and covariance of (angle, rate) samples inside a segment.
struct PhaseStats {
  double mx = kNaN, my = kNaN, sxx = 0, syy = 0, sxy = 0;
  int n = 0;
};

PhaseStats Phase(const std::vector<const Timeseries*>& runs, const SegmentSpan& seg,
                 const std::string& angle, const std::string& rate) {
  std::vector<double> a, r;
  for (const Timeseries* ts : runs) {
    const auto& x = ts->Column("x");
    const auto& ca = ts->Column(angle);
    const auto& cr = ts->Column(rate);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (x[i] >= seg.x_begin && x[i] < seg.x_end && std::isfinite(ca[i]) && std::isfinite(cr[i])) {
        a.push_back(RadToDeg(ca[i]));
        r.push_back(RadToDeg(cr[i]));
      }
    }
  }
  PhaseStats p;
  p.n = static_cast<int>(a.size());
  if (p.n < 2) return p;
  double sa = 0, sr = 0;
  for (int i = 0; i < p.n; ++i) {
    sa += a[i];
    sr += r[i];
  }
  p.mx = sa / p.n;
  p.my = sr / p.n;
  for (int i = 0; i < p.n; ++i) {
    p.sxx += (a[i] - p.mx) * (a[i] - p.mx) / p.n;
    p.syy += (r[i] - p.my) * (r[i] - p.my) / p.n;
    p.sxy += (a[i] - p.mx) * (r[i] - p.my) / p.n;
  }
  return p;
}

/// Phase-plane chart of one angle (Figure 13): one-sigma ellipse per mode and segment.
std::string EllipseChart(const std::string& title, const std::string& angle,
                         const std::string& rate, const std::vector<std::string>& modes,
                         const std::map<std::string, std::vector<const Timeseries*>>& by_mode,
                         const std::vector<SegmentSpan>& segs) {
  const double cell = 150, H = 190;
  const double W = cell * static_cast<double>(segs.size()) + 20;
  std::string svg = "<svg xmlns='http://www.w3.org/2000/svg' width='" + Fmt(W, 0) + "' height='" +
                    Fmt(H, 0) + "' font-family='sans-serif' font-size='10'>";
  svg += "<text x='10' y='14' font-size='13'>" + HtmlEscape(title) + "</text>";
  // Common scale: the largest 2-sigma extent over all modes and segments.
  double ext_a = 0.5, ext_r = 5.0;
  std::map<std::string, std::vector<PhaseStats>> stats;
  for (const auto& mode : modes) {
    for (const auto& seg : segs) {
      const PhaseStats p = Phase(by_mode.at(mode), seg, angle, rate);
      stats[mode].push_back(p);
      if (p.n >= 2) {
        ext_a = std::max(ext_a, std::abs(p.mx) + 2.2 * std::sqrt(p.sxx));
        ext_r = std::max(ext_r, std::abs(p.my) + 2.2 * std::sqrt(p.syy));
      }
    }
  }
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const double cx = 10 + cell * static_cast<double>(k) + cell / 2, cy = 30 + (H - 50) / 2;
    const double sx = (cell / 2 - 10) / ext_a, sy = ((H - 50) / 2) / ext_r;
    svg += "<rect x='" + Fmt(cx - cell / 2 + 5, 0) + "' y='30' width='" + Fmt(cell - 10, 0) +
           "' height='" + Fmt(H - 50, 0) + "' fill='none' stroke='#ccc'/>";
    svg += "<line x1='" + Fmt(cx - cell / 2 + 5, 0) + "' y1='" + Fmt(cy, 0) + "' x2='" +
           Fmt(cx + cell / 2 - 5, 0) + "' y2='" + Fmt(cy, 0) + "' stroke='#eee'/>";
    svg += "<text x='" + Fmt(cx, 0) + "' y='" + Fmt(H - 6, 0) + "' text-anchor='middle'>" +
           HtmlEscape(segs[k].name) + "</text>";
    for (std::size_t m = 0; m < modes.size(); ++m) {
      const PhaseStats& p = stats[modes[m]][k];
      if (p.n < 2) continue;
      // Principal axes of the covariance in pixel space (screen y points down, which the
      // negated rotation below accounts for).
      const double A = p.sxx * sx * sx, C = p.syy * sy * sy, Bc = p.sxy * sx * sy;
      const double root = std::sqrt(0.25 * (A - C) * (A - C) + Bc * Bc);
      const double a_px = std::sqrt(std::max(0.0, 0.5 * (A + C) + root));
      const double b_px = std::sqrt(std::max(0.0, 0.5 * (A + C) - root));
      const double theta = 0.5 * std::atan2(2 * Bc, A - C);
      const double ex = cx + p.mx * sx, ey = cy - p.my * sy;
      svg += "<ellipse cx='" + Fmt(ex, 1) + "' cy='" + Fmt(ey, 1) + "' rx='" + Fmt(a_px, 1) +
             "' ry='" + Fmt(b_px, 1) + "' transform='rotate(" + Fmt(-RadToDeg(theta), 1) + " " +
             Fmt(ex, 1) + " " + Fmt(ey, 1) + ")' fill='none' stroke='" +
             kColors[m % kColors.size()] + "' stroke-width='1.5'/>";
      svg += "<circle cx='" + Fmt(ex, 1) + "' cy='" + Fmt(ey, 1) + "' r='2' fill='" +
             kColors[m % kColors.size()] + "'/>";
    }
  }
  svg += "<text x='" + Fmt(W - 10, 0) +
         "' y='14' text-anchor='end' fill='#555'>axes: " + HtmlEscape(angle) + " &#177;" +
         Fmt(ext_a, 1) + " deg, rate &#177;" + Fmt(ext_r, 1) + " deg/s</text>";
  return svg + "</svg>";
}

std::string Legend(const std::vector<std::string>& modes) {
  std::string html = "<p>";
  for (std::size_t m = 0; m < modes.size(); ++m) {
    html += "<span style='color:" + kColors[m % kColors.size()] + "'>&#9632; " +
            HtmlEscape(modes[m]) + "</span> &nbsp; ";
  }
  return html + "</p>";
}

/// The course's height along x (centre line and highest point across the width), on the same
/// x axis as LineChart.
std::string ProfileChart(const CourseProfile& p, const std::vector<SegmentSpan>& segs,
                         double x_end) {
  const double W = 860, H = 130, L = 60, R = 20, T = 22, B = 30;
  double z_lo = 0.0, z_hi = 0.0;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    z_lo = std::min({z_lo, p.z_mid[i], p.z_max[i]});
    z_hi = std::max({z_hi, p.z_mid[i], p.z_max[i]});
  }
  if (z_hi - z_lo < 0.05) z_hi = z_lo + 0.05;
  auto px = [&](double x) { return L + (W - L - R) * x / x_end; };
  auto py = [&](double z) { return H - B - (H - T - B) * (z - z_lo) / (z_hi - z_lo); };
  std::string svg = "<svg xmlns='http://www.w3.org/2000/svg' width='" + Fmt(W, 0) + "' height='" +
                    Fmt(H, 0) + "' font-family='sans-serif' font-size='11'>";
  svg += "<text x='" + Fmt(W / 2, 0) +
         "' y='14' text-anchor='middle' font-size='12'>course profile: ground height [m] "
         "(line: centre, shaded: highest across the width)</text>";
  std::string top, mid;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    if (p.x[i] < 0 || p.x[i] > x_end) continue;
    top += Fmt(px(p.x[i]), 1) + "," + Fmt(py(p.z_max[i]), 1) + " ";
    mid += (mid.empty() ? "M" : "L") + Fmt(px(p.x[i]), 1) + "," + Fmt(py(p.z_mid[i]), 1) + " ";
  }
  svg += "<polygon points='" + Fmt(px(0), 1) + "," + Fmt(H - B, 0) + " " + top + Fmt(px(x_end), 1) +
         "," + Fmt(H - B, 0) + "' fill='#c8b89a'/>";
  svg += "<path d='" + mid + "' fill='none' stroke='#5d4037' stroke-width='1.4'/>";
  for (const auto& s : segs) {
    svg += "<line x1='" + Fmt(px(s.x_begin), 1) + "' y1='" + Fmt(T, 0) + "' x2='" +
           Fmt(px(s.x_begin), 1) + "' y2='" + Fmt(H - B, 0) +
           "' stroke='#888' stroke-dasharray='3,3'/>";
  }
  svg += "<text x='" + Fmt(L - 5, 0) + "' y='" + Fmt(py(z_hi) + 4, 1) + "' text-anchor='end'>" +
         Fmt(z_hi, 2) + "</text><text x='" + Fmt(L - 5, 0) + "' y='" + Fmt(py(z_lo) + 4, 1) +
         "' text-anchor='end'>" + Fmt(z_lo, 2) + "</text>";
  for (double x = 0; x <= x_end + 1e-9; x += 1.0) {
    svg += "<text x='" + Fmt(px(x), 1) + "' y='" + Fmt(H - B + 14, 0) + "' text-anchor='middle'>" +
           Fmt(x, 0) + "</text>";
  }
  return svg + "</svg>";
}

/// Per set, the simulator diagnostics and the power breakdown of every segment and of the
/// whole course (experiment.json sets.MODE.physics; criteria in sim/diagnostics.h).
std::string PhysicsTables(const nlohmann::json& j, const std::vector<std::string>& modes,
                          const std::vector<SegmentSpan>& segments) {
  auto num = [](const nlohmann::json& v) { return v.is_null() ? kNaN : v.get<double>(); };
  std::string html =
      "<h2>Why a set costs what it costs: simulator diagnostics and power per segment</h2>"
      "<p>Over every run of the set (finished or not): toe strikes and stumbles per metre of "
      "progress, mean slip speed of stance feet, share of servo time at the torque limit, "
      "overload trips, speed lost against the nominal speed of (9), and the mean power of each "
      "term [W]. Ground truth from the simulator, not available on the robot.</p>";
  for (const auto& mode : modes) {
    if (!j["sets"].contains(mode) || !j["sets"][mode].contains("physics")) continue;
    const auto& phys = j["sets"][mode]["physics"];
    html += "<h3>" + HtmlEscape(mode) +
            "</h3><table><tr><th>segment</th><th>toe strikes/m</th><th>stumbles/m</th>"
            "<th>slip [mm/s]</th><th>at torque limit [%]</th><th>joint torque RMS [N m]</th>"
            "<th>trips</th>"
            "<th>speed lost [%]</th><th>PCs</th><th>periph.</th><th>servo standby</th>"
            "<th>copper</th><th>gear</th><th>mechanical</th><th>total [W]</th></tr>";
    std::vector<std::string> names;
    for (const auto& s : segments) names.push_back(s.name);
    names.push_back("total");
    for (const auto& name : names) {
      if (!phys.contains(name) || phys[name].is_null()) continue;
      const auto& p = phys[name];
      const auto& w = p["power_w"];
      html += "<tr><td>" + HtmlEscape(name) + "</td><td>" + Fmt(num(p["toe_strikes_per_m"]), 1) +
              "</td><td>" + Fmt(num(p["stumbles_per_m"]), 1) + "</td><td>" +
              Fmt(1e3 * num(p["slip_speed"]), 1) + "</td><td>" +
              Fmt(100.0 * num(p["torque_limit_share"]), 2) + "</td><td>" +
              Fmt(num(p["joint_torque_rms"]), 3) + "</td><td>" +
              std::to_string(p["overload_trips"].get<int>()) + "</td><td>" +
              Fmt(100.0 * num(p["speed_lost"]), 1) + "</td>";
      for (const char* term :
           {"computers", "peripherals", "electronics", "copper", "gear", "mechanical", "total"}) {
        html += "<td>" + Fmt(num(w[term]), 1) + "</td>";
      }
      html += "</tr>";
    }
    html += "</table>";
  }
  return html;
}

/// One series of points with optional error bars (slope and stroke figures).
struct PointSeries {
  std::string name;
  std::string color;
  std::vector<double> x, y, err;  ///< err: empty or NaN for none
  std::vector<bool> open;         ///< drawn as an open marker (empty: all filled)
  std::string dash;
};

/// A panel's y range: 0 (or the data's minimum when `from_zero` is false) to the largest value
/// plus its error, widened where flat and padded by 8 % (at the bottom only when not from zero).
std::pair<double, double> PanelYRange(const std::vector<PointSeries>& series, bool from_zero) {
  double y_lo = from_zero ? 0.0 : kInf, y_hi = from_zero ? 0.0 : -kInf;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      const double e = i < s.err.size() && std::isfinite(s.err[i]) ? s.err[i] : 0.0;
      if (!std::isfinite(s.y[i])) continue;
      y_hi = std::max(y_hi, s.y[i] + e);
      y_lo = std::min(y_lo, s.y[i] - e);
    }
  }
  if (!std::isfinite(y_lo) || !std::isfinite(y_hi)) y_lo = y_hi = 0.0;
  if (y_hi - y_lo <= 1e-9) y_hi = y_lo + (from_zero ? 1.0 : std::max(1e-3, 0.1 * std::abs(y_lo)));
  const double pad = 0.08 * (y_hi - y_lo);
  y_hi += pad;
  if (!from_zero) y_lo -= pad;
  return {y_lo, y_hi};
}

/// A panel's frame, y grid with labels, x tick labels and x axis label.
std::string PanelAxes(const PlotArea& a, const std::string& x_label,
                      const std::vector<double>& x_ticks, int x_digits) {
  const double W = a.W, H = a.H, L = a.L, R = a.R, T = a.T, B = a.B;
  std::string svg = "<rect x='" + Fmt(L, 0) + "' y='" + Fmt(T, 0) + "' width='" +
                    Fmt(W - L - R, 0) + "' height='" + Fmt(H - T - B, 0) +
                    "' fill='none' stroke='#999'/>";
  const double span = a.y_hi - a.y_lo;
  const int digits = span < 0.05 ? 3 : span < 5 ? 2 : span < 50 ? 1 : 0;
  for (int i = 0; i <= 4; ++i) {
    const double y = a.y_lo + span * i / 4;
    svg += "<line x1='" + Fmt(L, 0) + "' y1='" + Fmt(a.py(y), 1) + "' x2='" + Fmt(W - R, 0) +
           "' y2='" + Fmt(a.py(y), 1) + "' stroke='#eee'/><text x='" + Fmt(L - 3, 0) + "' y='" +
           Fmt(a.py(y) + 3, 1) + "' text-anchor='end'>" + Fmt(y, digits) + "</text>";
  }
  for (double x : x_ticks) {
    svg += "<text x='" + Fmt(a.px(x), 1) + "' y='" + Fmt(H - B + 12, 0) +
           "' text-anchor='middle'>" + Fmt(x, x_digits) + "</text>";
  }
  svg += "<text x='" + Fmt(L + (W - L - R) / 2, 0) + "' y='" + Fmt(H - 6, 0) +
         "' text-anchor='middle' fill='#555'>" + HtmlEscape(x_label) + "</text>";
  return svg;
}

/// One point series: each point's error bar and marker, then the line joining the points (the
/// pen lifted over non-finite values).
std::string PanelSeries(const PlotArea& a, const PointSeries& s) {
  std::string svg;
  std::string path;
  bool pen = false;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!std::isfinite(s.y[i])) {
      pen = false;
      continue;
    }
    path += (pen ? "L" : "M") + Fmt(a.px(s.x[i]), 1) + "," + Fmt(a.py(s.y[i]), 1) + " ";
    pen = true;
    const double e = i < s.err.size() ? s.err[i] : kNaN;
    if (std::isfinite(e) && e > 0.0) {
      svg += "<line x1='" + Fmt(a.px(s.x[i]), 1) + "' y1='" + Fmt(a.py(s.y[i] - e), 1) + "' x2='" +
             Fmt(a.px(s.x[i]), 1) + "' y2='" + Fmt(a.py(s.y[i] + e), 1) + "' stroke='" + s.color +
             "'/>";
    }
    const bool open = i < s.open.size() && s.open[i];
    svg += "<circle cx='" + Fmt(a.px(s.x[i]), 1) + "' cy='" + Fmt(a.py(s.y[i]), 1) +
           "' r='2.6' fill='" + (open ? std::string("white") : s.color) + "' stroke='" + s.color +
           "'/>";
  }
  svg += "<path d='" + path + "' fill='none' stroke='" + s.color + "' stroke-width='1.4'" +
         (s.dash.empty() ? "" : " stroke-dasharray='" + s.dash + "'") + "/>";
  return svg;
}

/// A small chart of point series joined by lines, x from x_lo to x_hi (may be reversed), y from
/// 0 (or the data's minimum when it is negative) to the largest value plus its error.
std::string Panel(const std::string& title, const std::string& x_label,
                  const std::vector<PointSeries>& series, double x_lo, double x_hi,
                  const std::vector<double>& x_ticks, int x_digits, double W = 280, double H = 175,
                  bool from_zero = true) {
  const auto [y_lo, y_hi] = PanelYRange(series, from_zero);
  const PlotArea a{W, H, 46, 8, 20, 34, x_lo, x_hi, y_lo, y_hi};
  std::string svg = "<svg xmlns='http://www.w3.org/2000/svg' width='" + Fmt(W, 0) + "' height='" +
                    Fmt(H, 0) + "' font-family='sans-serif' font-size='10'>";
  svg += "<text x='" + Fmt(a.L + (W - a.L - a.R) / 2, 0) +
         "' y='13' text-anchor='middle' "
         "font-size='11'>" +
         HtmlEscape(title) + "</text>";
  svg += PanelAxes(a, x_label, x_ticks, x_digits);
  for (const auto& s : series) svg += PanelSeries(a, s);
  return svg + "</svg>";
}

double NumOf(const nlohmann::json& v) { return v.is_number() ? v.get<double>() : kNaN; }

/// The slope table's heading and the paragraph saying what its figures are; `common`: the
/// ramps every run of every set crossed (experiment.json slopes.common_ramps).
std::string SlopeTableIntro(const nlohmann::json& common) {
  std::string names;
  for (const auto& n : common) names += (names.empty() ? "" : ", ") + n.get<std::string>();
  return "<h2 id='slope-table'>Slopes: one row per figure, one column per set</h2><p>Highest "
         "slope crossed: the "
         "steepest up, down or cross ramp a run crossed, per run, then the mean (lowest&ndash;"
         "highest) over the set's runs. The other figures are per run over the ramps that every "
         "run of every set crossed (" +
         (names.empty() ? std::string("none") : HtmlEscape(names)) +
         "), then mean &plusmn; std over runs: CoT (23) of those ramps together, delivered joint "
         "torque per joint type (the six servos of a type: mean |&tau;| and the largest |&tau;| "
         "on any tick), the servos' copper loss, NESM of the commanded stance feet (mean, and "
         "the lowest of a run, sampled at the log rate) and the stance feet's slip.</p><table>"
         "<tr><th>figure</th>";
}

/// Per set, the slope experiment's table (experiment.json sets.SET.slopes), one column per set.
std::string SlopeTable(const nlohmann::json& j, const std::vector<std::string>& modes) {
  std::string html = SlopeTableIntro(j["slopes"]["common_ramps"]);
  for (const auto& m : modes) html += "<th>" + HtmlEscape(m) + "</th>";
  html += "</tr>";
  auto row = [&](const std::string& label, auto cell) {
    html += "<tr><td>" + label + "</td>";
    for (const auto& m : modes) {
      const auto& t = j["sets"][m];
      html +=
          "<td>" + (t.contains("slopes") ? cell(t["slopes"]) : std::string("&ndash;")) + "</td>";
    }
    html += "</tr>";
  };
  auto pm = [](const nlohmann::json& s, int digits, double scale = 1.0) {
    if (s.is_null()) return std::string("&ndash;");
    return Fmt(scale * NumOf(s["mean"]), digits) + " &plusmn; " +
           Fmt(scale * NumOf(s["std"]), digits);
  };
  auto common_pm = [&](const char* key, int digits, double scale = 1.0) {
    return [=](const nlohmann::json& t) {
      return t["common"].is_null() ? std::string("&ndash;") : pm(t["common"][key], digits, scale);
    };
  };
  row("runs (finished, fell)", [](const nlohmann::json& t) {
    return std::to_string(t["runs"].get<int>()) + " (" + std::to_string(t["finished"].get<int>()) +
           ", " + std::to_string(t["fell"].get<int>()) + ")";
  });
  row("highest slope crossed [deg]", [](const nlohmann::json& t) {
    const auto& h = t["highest_slope_deg"];
    return Fmt(NumOf(h["mean"]), 1) + " (" + Fmt(NumOf(h["min"]), 0) + "&ndash;" +
           Fmt(NumOf(h["max"]), 0) + ")";
  });
  row("CoT", common_pm("cot", 2));
  for (std::size_t k = 0; k < kJointsPerLeg; ++k) {
    const std::string joint = kJointNames[k];
    row(joint + " torque: mean | peak [N m]", [&](const nlohmann::json& t) {
      if (t["common"].is_null()) return std::string("&ndash;");
      const auto& q = t["common"]["torque_by_joint"][joint];
      return pm(q["mean"], 3) + " | " + pm(q["peak"], 2);
    });
  }
  row("copper loss [W]", common_pm("copper_w", 1));
  row("NESM mean [mm]", common_pm("nesm_mean", 1, 1e3));
  row("NESM lowest [mm]", common_pm("nesm_min", 1, 1e3));
  row("stance slip speed [mm/s]", common_pm("slip_speed", 1, 1e3));
  row("stance slip [m]", common_pm("slip_m", 2));
  return html + "</table>";
}

/// Torque and CoT against slope angle per set (issue 12 item 5): one column per ramp profile,
/// one row per figure; the level segments are the 0 deg point of every profile. Error bars: one
/// standard deviation over the runs that crossed the segment.
std::string SlopeFigure(const nlohmann::json& j, const std::vector<std::string>& modes) {
  const std::vector<std::string> profiles = {"up", "down", "cross"};
  double max_angle = 10.0;
  for (const auto& seg : j["slopes"]["segments"]) {
    max_angle = std::max(max_angle, seg["angle_deg"].get<double>());
  }
  std::vector<double> ticks;
  for (double a = 0.0; a <= max_angle + 1e-9; a += 10.0) ticks.push_back(a);
  struct Row {
    std::string title;
    std::function<nlohmann::json(const nlohmann::json&)> stats;
  };
  std::vector<Row> rows = {{"CoT", [](const nlohmann::json& r) { return r["cot"]; }}};
  for (std::size_t k = 0; k < kJointsPerLeg; ++k) {
    const std::string joint = kJointNames[k];
    rows.push_back({joint + " mean |tau| [N m]", [joint](const nlohmann::json& r) {
                      return r["torque_by_joint"][joint]["mean"];
                    }});
  }
  std::string html =
      "<h2 id='torque-cot-vs-slope'>Torque and CoT against slope angle (issue 12)</h2>" +
      Legend(modes) +
      "<p>Per segment, every run that crossed it: mean &plusmn; one std over those runs. Columns: "
      "up, down and cross ramps; 0&deg;: the level segments together. Joint torque: mean |&tau;| "
      "of the six servos of a type (sim/diagnostics.h). Points of the sets are drawn a little "
      "apart along x so that their bars do not hide each other.</p>"
      "<div style='display:flex;flex-wrap:wrap;gap:4px'>";
  for (const auto& row : rows) {
    for (const auto& profile : profiles) {
      std::vector<PointSeries> series;
      for (std::size_t m = 0; m < modes.size(); ++m) {
        const auto& set = j["sets"][modes[m]];
        if (!set.contains("slopes")) continue;
        PointSeries s{modes[m], kColors[m % kColors.size()], {}, {}, {}, {}, ""};
        const double jitter =
            0.6 * (static_cast<double>(m) - 0.5 * (static_cast<double>(modes.size()) - 1.0));
        for (const auto& r : set["slopes"]["by_segment"]) {
          const std::string p = r["profile"].get<std::string>();
          if (p != profile && p != "level") continue;
          const auto st = row.stats(r);
          s.x.push_back(r["angle_deg"].get<double>() + jitter);
          s.y.push_back(NumOf(st["mean"]));
          s.err.push_back(NumOf(st["std"]));
        }
        series.push_back(s);
      }
      html += Panel(profile + ": " + row.title, "slope [deg]", series, -2.0, max_angle + 2.0, ticks,
                    0, 290, 165);
    }
  }
  return html + "</div>";
}

/// The analysis of `leg` for set `variant` up `slope_deg`; nullptr when there is none.
const StrokeAnalysis* FindStroke(const std::vector<StrokeAnalysis>& strokes,
                                 const std::string& variant, double slope_deg, LegId leg) {
  for (const auto& a : strokes) {
    if (a.variant == variant && a.slope_deg == slope_deg && a.leg == leg) return &a;
  }
  return nullptr;
}

/// The ellipsoid figure's heading, legend and the paragraph saying what its panels are; `h`:
/// the stroke's half length [m].
std::string EllipsoidIntro(const std::vector<std::string>& modes, LegId leg, double h) {
  return "<h2 id='force-ellipsoid'>Force ellipsoid and manipulability (2) along the stance "
         "stroke (sec 3.2)</h2>" +
         Legend(modes) + "<p>Leg " + std::string(kLegNames[Idx(leg)]) + " (paper leg " +
         std::to_string(PaperNumber(leg)) +
         "), its foot moving through the stance stroke from the front (+" + Fmt(1e3 * h, 0) +
         " mm along x<sub>B</sub>) to the rear (&minus;" + Fmt(1e3 * h, 0) +
         " mm) on a ramp rising ahead, computed from the robot model with the controller's "
         "placement of the foot and each set's foot orientation (ellipsoid_analysis.h; all six "
         "legs in force_ellipsoid.json). Top row: |strongest force axis &middot; gravity| (what "
         "the aligned orientation maximises at the nominal stance foot). Middle: the joint "
         "torque norm ||J<sub>v</sub><sup>T</sup> &gcirc;|| that holds one newton of foot force "
         "along gravity. Bottom: the velocity ellipsoid volume (2). The y axes of this figure do "
         "not start at 0. Open markers: the orientation is not "
         "exactly reachable there (the controller then blends towards the vertical tarsus).</p>"
         "<div style='display:flex;flex-wrap:wrap;gap:4px'>";
}

/// Per figure (rows) and slope (columns), the figure against the stroke position, per set.
std::string StrokePanels(const std::vector<StrokeAnalysis>& strokes,
                         const std::vector<double>& slopes, const std::vector<std::string>& modes,
                         LegId leg, double h) {
  std::vector<double> ticks = {h, h / 2, 0.0, -h / 2, -h};
  struct Row {
    std::string title;
    double (*get)(const StrokePoint&);
    double scale;
  };
  const Row rows[] = {
      {"alignment |a.g|", [](const StrokePoint& p) { return p.alignment; }, 1.0},
      {"torque per newton [N m/N]", [](const StrokePoint& p) { return p.torque_per_newton; }, 1.0},
      {"V of (2) [1e-3 m^3]", [](const StrokePoint& p) { return p.volume; }, 1e3}};
  std::string html;
  for (const auto& row : rows) {
    for (double slope : slopes) {
      std::vector<PointSeries> series;
      for (std::size_t m = 0; m < modes.size(); ++m) {
        const StrokeAnalysis* a = FindStroke(strokes, modes[m], slope, leg);
        if (a == nullptr) continue;
        PointSeries s{modes[m], kColors[m % kColors.size()], {}, {}, {}, {}, ""};
        for (const auto& p : a->points) {
          s.x.push_back(p.s);
          s.y.push_back(row.scale * row.get(p));
          s.open.push_back(p.status != kinematics::IkStatus::kReached);
        }
        series.push_back(s);
      }
      html += Panel(Fmt(slope, 0) + " deg: " + row.title, "stroke position [m] (front to rear)",
                    series, h * 1.08, -h * 1.08, ticks, 2, 290, 165, false);
    }
  }
  return html;
}

/// One set's force ellipses up one slope, in the vertical plane through the direction of
/// travel: the ground through the feet, gravity, the ellipses at five stroke points.
/// `scale_f`: drawn length per unit of the ellipses' semi-axes [px].
std::string EllipseDrawing(const StrokeAnalysis& a, const std::string& mode,
                           const std::string& color, double slope, double scale_f) {
  const double W = 290, H = 190, scale_m = 900.0;
  std::string svg = "<svg xmlns='http://www.w3.org/2000/svg' width='" + Fmt(W, 0) + "' height='" +
                    Fmt(H, 0) +
                    "' font-family='sans-serif' font-size='10'><rect x='0.5' y='0.5' "
                    "width='" +
                    Fmt(W - 1, 0) + "' height='" + Fmt(H - 1, 0) + "' fill='none' stroke='#ccc'/>";
  svg += "<text x='6' y='13' fill='" + color + "'>" + HtmlEscape(mode) + ", " + Fmt(slope, 0) +
         " deg (delta_d " + Fmt(RadToDeg(a.orientation.delta), 0) + ", beta_d " +
         Fmt(RadToDeg(a.orientation.beta), 0) + " deg)</text>";
  const Vec2 mid = a.points[a.points.size() / 2].p_plane;
  auto sx = [&](double x) { return W / 2 + scale_m * (x - mid.x()); };
  auto sy = [&](double z) { return H / 2 + 10 - scale_m * (z - mid.y()); };
  const Vec2 front = a.points.front().p_plane, rear = a.points.back().p_plane;
  const Vec2 g0 = rear - 0.4 * (front - rear), g1 = front + 0.4 * (front - rear);
  svg += "<line x1='" + Fmt(sx(g0.x()), 1) + "' y1='" + Fmt(sy(g0.y()), 1) + "' x2='" +
         Fmt(sx(g1.x()), 1) + "' y2='" + Fmt(sy(g1.y()), 1) +
         "' stroke='#a08060' stroke-width='2'/>";
  svg += "<line x1='" + Fmt(W - 20, 0) + "' y1='24' x2='" + Fmt(W - 20, 0) +
         "' y2='58' stroke='#888' stroke-width='2'/><polygon points='" + Fmt(W - 24, 0) + ",56 " +
         Fmt(W - 16, 0) + ",56 " + Fmt(W - 20, 0) + ",64' fill='#888'/>";
  const std::size_t n = a.points.size();
  for (std::size_t k = 0; k < n; k += std::max<std::size_t>(1, (n - 1) / 4)) {
    const StrokePoint& p = a.points[k];
    const double cx = sx(p.p_plane.x()), cy = sy(p.p_plane.y());
    svg += "<ellipse cx='" + Fmt(cx, 1) + "' cy='" + Fmt(cy, 1) + "' rx='" +
           Fmt(scale_f * p.ellipse_major, 1) + "' ry='" + Fmt(scale_f * p.ellipse_minor, 1) +
           "' transform='rotate(" + Fmt(-RadToDeg(p.ellipse_angle), 1) + " " + Fmt(cx, 1) + " " +
           Fmt(cy, 1) + ")' fill='" + color + "' fill-opacity='0.12' stroke='" + color + "'" +
           (p.status != kinematics::IkStatus::kReached ? " stroke-dasharray='3,2'" : "") +
           "/><circle cx='" + Fmt(cx, 1) + "' cy='" + Fmt(cy, 1) + "' r='1.8' fill='black'/>";
  }
  svg += "<text x='6' y='" + Fmt(H - 6, 0) + "' fill='#555'>means: align. " +
         Fmt(a.alignment_mean, 3) + ", torque/N " + Fmt(a.torque_per_newton_mean, 3) +
         "; forward &#8594;</text>";
  return svg + "</svg>";
}

/// The ellipsoids themselves, projected on the vertical plane through the direction of travel:
/// one drawing per set (rows) and slope (columns), all to one scale; nothing when no ellipse
/// has a size.
std::string EllipseDrawings(const std::vector<StrokeAnalysis>& strokes,
                            const std::vector<double>& slopes,
                            const std::vector<std::string>& modes, LegId leg) {
  double largest = 0.0;
  for (const auto& a : strokes) {
    if (a.leg != leg) continue;
    for (const auto& p : a.points) largest = std::max(largest, p.ellipse_major);
  }
  if (!(largest > 0.0)) return "";
  std::string html =
      "<p>The force ellipsoid {f : ||J<sub>v</sub><sup>T</sup> f|| &le; 1} projected on the "
      "vertical plane through the direction of travel (forward to the right, z up: in stance "
      "the foot moves from right to left), at five points of the stroke, for each set (rows) and "
      "slope (columns); the grey arrow is gravity, the line "
      "through the feet the ground. Semi-axes drawn to one scale (the longest: " +
      Fmt(largest, 0) +
      " N per N m of torque norm). The longer the ellipse along gravity, the less torque the leg "
      "spends holding the body up.</p><div id='force-ellipsoid-drawing' "
      "style='display:flex;flex-wrap:wrap;gap:4px'>";
  for (std::size_t m = 0; m < modes.size(); ++m) {
    for (double slope : slopes) {
      const StrokeAnalysis* a = FindStroke(strokes, modes[m], slope, leg);
      if (a == nullptr) continue;
      html += EllipseDrawing(*a, modes[m], kColors[m % kColors.size()], slope, 34.0 / largest);
    }
  }
  return html + "</div>";
}

/// The sec 3.2 analysis along one stance stroke (ellipsoid_analysis.h) for one leg: per slope,
/// |strongest force axis . gravity|, torque norm per newton along gravity and (2) against the
/// stroke position, per set; then the force ellipsoids drawn at five stroke points.
std::string EllipsoidFigure(const std::vector<StrokeAnalysis>& strokes,
                            const StrokeRequest& request, const std::vector<std::string>& modes,
                            LegId leg) {
  // The leg asked for, or the first one analysed when that one was not.
  if (std::none_of(strokes.begin(), strokes.end(),
                   [leg](const StrokeAnalysis& a) { return a.leg == leg; })) {
    leg = strokes.front().leg;
  }
  const double h = request.stroke_half_length;
  return EllipsoidIntro(modes, leg, h) + StrokePanels(strokes, request.slopes_deg, modes, leg, h) +
         "</div>" + EllipseDrawings(strokes, request.slopes_deg, modes, leg);
}

}  // namespace

std::string HtmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

BinnedSeries BinShare(const std::vector<const Timeseries*>& runs, const std::string& column,
                      double value, double x_end, double bin) {
  return Bin(runs, x_end, bin, [&](const Timeseries& ts, std::size_t first, std::size_t last) {
    if (!ts.Has(column)) return kNaN;
    const auto& c = ts.Column(column);
    double hits = 0;
    for (std::size_t i = first; i <= last; ++i) hits += c[i] == value ? 1.0 : 0.0;
    return hits / static_cast<double>(last - first + 1);
  });
}

BinnedSeries BinCot(const std::vector<const Timeseries*>& runs, double x_end, double bin,
                    double mass) {
  return Bin(runs, x_end, bin, [mass](const Timeseries& ts, std::size_t first, std::size_t last) {
    const auto& t = ts.Column("t");
    const auto& x = ts.Column("x");
    const auto& p = ts.Column("power");
    double sum = 0.0;
    for (std::size_t i = first; i <= last; ++i) sum += p[i];
    const double mean_power = sum / static_cast<double>(last - first + 1);
    const double v = (x[last] - x[first]) / (t[last] - t[first]);
    return v > 1e-4 ? mean_power / (mass * kGravity * v) : kNaN;
  });
}

BinnedSeries BinColumn(const std::vector<const Timeseries*>& runs, const std::string& column,
                       double x_end, double bin, double lo, double hi, bool percent) {
  return Bin(runs, x_end, bin, [&](const Timeseries& ts, std::size_t first, std::size_t last) {
    const auto& c = ts.Column(column);
    double sum = 0.0;
    for (std::size_t i = first; i <= last; ++i) sum += c[i];
    const double mean = sum / static_cast<double>(last - first + 1);
    return percent ? 100.0 * (mean - lo) / (hi - lo) : mean;
  });
}

namespace {

/// The finished runs' series of each mode (every mode present, empty when none finished).
using RunsByMode = std::map<std::string, std::vector<const Timeseries*>>;

/// A JSON number, NaN for null.
double NumOrNaN(const nlohmann::json& v) { return v.is_null() ? kNaN : v.get<double>(); }

RunsByMode FinishedRunsByMode(const ReportInput& in, const std::vector<std::string>& modes) {
  RunsByMode by_mode;
  for (const auto& mode : modes) by_mode[mode] = {};
  for (const auto& r : in.runs) {
    if (r.finished && by_mode.count(r.mode)) by_mode[r.mode].push_back(&r.series);
  }
  return by_mode;
}

std::string RawResultsLink(const ReportInput& in) {
  return "<p>Raw results: <a href='" + HtmlEscape(in.raw_json_href) + "'>" +
         HtmlEscape(in.raw_json_href) + "</a></p>";
}

/// The page's head, title, notes and the link to the raw results.
std::string ReportHead(const ReportInput& in) {
  std::string html =
      "<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + HtmlEscape(in.title) +
      "</title><style>body{font-family:sans-serif;margin:24px;max-width:920px}"
      "table{border-collapse:collapse;margin:8px 0 16px}td,th{border:1px solid #ccc;"
      "padding:3px 8px;text-align:right}th{background:#f4f4f4}td:first-child{text-align:left}"
      ".note{color:#8a5a00}</style></head><body>";
  html += "<h1>" + HtmlEscape(in.title) + "</h1>";
  for (const auto& note : in.notes) html += "<p class='note'>" + HtmlEscape(note) + "</p>";
  return html + RawResultsLink(in);
}

/// The robot on each segment (embedded PNGs); nothing without pictures or a note.
std::string SegmentPictures(const ReportInput& in) {
  if (in.pictures.empty() && in.pictures_note.empty()) return "";
  std::string html = "<h2>The robot on each segment</h2>";
  if (!in.pictures_note.empty()) html += "<p class='note'>" + HtmlEscape(in.pictures_note) + "</p>";
  html += "<div style='display:flex;flex-wrap:wrap;gap:8px'>";
  for (const auto& pic : in.pictures) {
    html += "<figure style='margin:0;width:300px'><img style='width:300px' alt='segment " +
            HtmlEscape(pic.segment) + "' src='data:image/png;base64," +
            EncodeBase64(pic.png.data(), pic.png.size()) + "'><figcaption style='font-size:12px'>" +
            HtmlEscape(pic.caption) + "</figcaption></figure>";
  }
  return html + "</div>";
}

/// Links to every run's 3D replay; nothing without links.
std::string RunLinks(const ReportInput& in) {
  if (in.run_links.empty()) return "";
  std::string html = "<h2>Watch the runs (3D replay in the browser)</h2><p>";
  for (const auto& link : in.run_links) {
    html += "<a href='" + HtmlEscape(link.href) + "'>" + HtmlEscape(link.label) + "</a> (" +
            HtmlEscape(link.outcome) + ") &nbsp; ";
  }
  return html + "</p>";
}

/// Overall CoT per set, and its reduction against the baseline.
std::string SetsTable(const nlohmann::json& j, const std::vector<std::string>& modes,
                      const std::string& baseline) {
  std::string html =
      "<h2>Sets</h2><table><tr><th>mode</th><th>finished / runs</th><th>fell</th>"
      "<th>CoT mean</th><th>CoT std</th><th>velocity [m/s]</th><th>CoT reduction vs " +
      HtmlEscape(baseline) + " [%]</th></tr>";
  for (const auto& mode : modes) {
    const auto& s = j["sets"][mode];
    const double red =
        j["reductions"].contains(mode) ? NumOrNaN(j["reductions"][mode]["cot_pct"]) : kNaN;
    html += "<tr><td>" + HtmlEscape(mode) + "</td><td>" + std::to_string(s["finished"].get<int>()) +
            " / " + std::to_string(s["attempted"].get<int>()) + "</td><td>" +
            std::to_string(s["fell"].get<int>()) + "</td><td>" + Fmt(NumOrNaN(s["cot_mean"])) +
            "</td><td>" + Fmt(NumOrNaN(s["cot_std"])) + "</td><td>" +
            Fmt(NumOrNaN(s["velocity_mean"]), 3) + "</td><td>" + Fmt(red) + "</td></tr>";
  }
  return html + "</table>";
}

/// One segment's row of the crossed-segments table: per set its figures, and for the sets other
/// than the baseline their change against it.
std::string CrossedRow(const nlohmann::json& j, const std::vector<std::string>& modes,
                       const std::string& baseline, const SegmentSpan& seg) {
  std::string html = "<tr><td>" + HtmlEscape(seg.name) + "</td>";
  const auto& base = j["sets"][baseline]["crossed"];
  for (const auto& mode : modes) {
    const auto& c = j["sets"][mode]["crossed"];
    if (!c.contains(seg.name)) {
      html += "<td colspan='4'></td>";
      continue;
    }
    const auto& x = c[seg.name];
    html += "<td>" + std::to_string(x["runs"].get<int>()) + "</td><td>" +
            Fmt(NumOrNaN(x["cot_mean"])) + " &plusmn; " + Fmt(NumOrNaN(x["cot_std"])) +
            "</td><td>" + Fmt(NumOrNaN(x["joint_torque_rms"]), 3) + " &plusmn; " +
            Fmt(NumOrNaN(x["joint_torque_rms_std"]), 3) + "</td><td>" +
            Fmt(NumOrNaN(x["copper_w"]), 1) + "</td>";
    if (mode != baseline) {
      const bool have = base.contains(seg.name);
      const auto change = [&](const char* key) {
        return have ? 100.0 * (NumOrNaN(x[key]) - NumOrNaN(base[seg.name][key])) /
                          NumOrNaN(base[seg.name][key])
                    : kNaN;
      };
      html += "<td>" + Fmt(change("cot_mean")) + "</td><td>" + Fmt(change("joint_torque_rms")) +
              "</td>";
    }
  }
  return html + "</tr>";
}

/// Every run that crossed a segment, finished or not (the slopes course's comparison).
std::string CrossedTable(const nlohmann::json& j, const std::vector<std::string>& modes,
                         const std::string& baseline, const std::vector<SegmentSpan>& segments) {
  std::string html =
      "<h2>Segments crossed</h2><p>Over every run that crossed the segment, finished or not "
      "(a run stuck later still measured it): runs, CoT, RMS of the 30 joint torques and the "
      "servos' copper loss, mean &plusmn; std; the change against " +
      HtmlEscape(baseline) + " in %. Aligned-foot fallback over stance ticks per set: ";
  for (const auto& mode : modes) {
    const auto& fb = j["sets"][mode]["alignment_fallback_pct"];
    if (fb.is_null() || fb["mean"].is_null()) continue;
    html += HtmlEscape(mode) + " " + Fmt(fb["mean"].get<double>(), 2) + " &plusmn; " +
            Fmt(NumOrNaN(fb["std"]), 2) + " %; ";
  }
  html += "</p><table><tr><th>segment</th>";
  for (const auto& mode : modes) {
    html += "<th>" + HtmlEscape(mode) +
            " runs</th><th>CoT</th><th>torque RMS [N m]</th>"
            "<th>copper [W]</th>";
    if (mode != baseline) html += "<th>&Delta;CoT [%]</th><th>&Delta;torque [%]</th>";
  }
  html += "</tr>";
  for (const auto& seg : segments) html += CrossedRow(j, modes, baseline, seg);
  return html + "</table>";
}

/// Table 3/4 style per adaptive set: CoT reduction and S_roll, S_pitch per segment.
std::string CriteriaTables(const nlohmann::json& j, const std::vector<std::string>& modes,
                           const std::string& baseline, const std::vector<SegmentSpan>& segments) {
  std::string html;
  for (const auto& mode : modes) {
    if (!j["reductions"].contains(mode)) continue;
    html += "<h2>Performance criteria: " + HtmlEscape(mode) + " vs " + HtmlEscape(baseline) +
            " (Tables 3/4 style)</h2><table><tr><th>segment</th><th>CoT reduction [%]</th>"
            "<th>S<sub>roll</sub> [%]</th><th>S<sub>pitch</sub> [%]</th></tr>";
    for (const auto& seg : segments) {
      const auto& r = j["reductions"][mode]["segments"];
      if (!r.contains(seg.name)) continue;
      html += "<tr><td>" + HtmlEscape(seg.name) + "</td><td>" +
              Fmt(NumOrNaN(r[seg.name]["cot_pct"])) + "</td><td>" +
              Fmt(NumOrNaN(r[seg.name]["s_roll"])) + "</td><td>" +
              Fmt(NumOrNaN(r[seg.name]["s_pitch"])) + "</td></tr>";
    }
    html += "</table>";
  }
  return html;
}

/// Figure 12/14 style: CoT and the adaptation parameters (in % of their Table 2 range) along
/// the course, binned over the finished runs.
std::string CotAndParametersFigure(const ReportInput& in, const std::vector<std::string>& modes,
                                   const RunsByMode& by_mode, double x_end) {
  std::vector<Series> cot_series, param_series;
  for (std::size_t m = 0; m < modes.size(); ++m) {
    const auto& runs = by_mode.at(modes[m]);
    const std::string color = kColors[m % kColors.size()];
    cot_series.push_back(
        {modes[m], color, BinCot(runs, x_end, in.bin_length, in.mass), m == 0, ""});
    param_series.push_back(
        {modes[m] + ": c_virt", color,
         BinColumn(runs, "c_virt", x_end, in.bin_length, in.ranges.c_min, in.ranges.c_max, true),
         false, ""});
    param_series.push_back(
        {modes[m] + ": f_stride", color,
         BinColumn(runs, "f_stride", x_end, in.bin_length, in.ranges.f_min, in.ranges.f_max, true),
         false, "6,3"});
    param_series.push_back(
        {modes[m] + ": h_stride", color,
         BinColumn(runs, "h_stride", x_end, in.bin_length, in.ranges.h_min, in.ranges.h_max, true),
         false, "2,2"});
  }
  std::string html = "<h2>CoT and adaptation parameters along the course (Figure 12/14 style)</h2>";
  html += Legend(modes);
  html += LineChart("(a) CoT, mean of finished runs; band: one std of " + modes.front(), "CoT",
                    cot_series, in.segments, x_end);
  html += LineChart(
      "(b) adaptation parameters in % of their Table 2 range "
      "(solid c_virt, dashed f_stride, dotted h_stride)",
      "% of range", param_series, in.segments, x_end);
  if (!in.profile.x.empty()) html += ProfileChart(in.profile, in.segments, x_end);
  return html;
}

/// Figure 14 style: the two roughness estimates, their combination (19) and its branch.
std::string RoughnessFigure(const ReportInput& in, const std::vector<std::string>& modes,
                            const RunsByMode& by_mode, double x_end) {
  std::vector<Series> rough_series;
  // Runs written before these columns existed are left out of this panel.
  auto all_have = [](const std::vector<const Timeseries*>& runs, const std::string& column) {
    return std::all_of(runs.begin(), runs.end(),
                       [&](const Timeseries* ts) { return ts->Has(column); });
  };
  for (std::size_t m = 0; m < modes.size(); ++m) {
    const auto& runs = by_mode.at(modes[m]);
    const std::string color = kColors[m % kColors.size()];
    for (const auto& [column, dash] :
         {std::pair<std::string, std::string>{"r_e", "6,3"}, {"r_p", "2,2"}, {"r_ep", ""}}) {
      if (!all_have(runs, column)) continue;
      rough_series.push_back({modes[m] + ": " + column, color,
                              BinColumn(runs, column, x_end, in.bin_length, 0, 1, false), false,
                              dash});
    }
    if (all_have(runs, "source")) {
      rough_series.push_back({modes[m] + ": proprio. branch", color,
                              BinShare(runs, "source", 2.0, x_end, in.bin_length), false, "1,4"});
    }
  }
  std::string html =
      "<h2>Roughness r_e, r_p and the branch of (19) along the course (Figure 14 style)</h2>";
  html += LineChart(
      "dashed r_e (12), dotted r_p (18), solid r_ep (19); sparse dots: share of samples on the "
      "proprioceptive branch of (19)",
      "[-]", rough_series, in.segments, x_end);
  if (!in.profile.x.empty()) html += ProfileChart(in.profile, in.segments, x_end);
  return html;
}

/// Figure 13 style: roll and pitch limit cycles per segment on the phase plane.
std::string LimitCycleFigure(const ReportInput& in, const std::vector<std::string>& modes,
                             const RunsByMode& by_mode) {
  std::string html = "<h2>Roll and pitch limit cycles on the phase plane (Figure 13 style)</h2>";
  html += Legend(modes);
  html +=
      "<p>Mean (dot) and one-standard-deviation ellipse of (angle, angular rate) per segment"
      " over all finished runs.</p>";
  html += EllipseChart("roll", "roll", "roll_rate", modes, by_mode, in.segments);
  html += EllipseChart("pitch", "pitch", "pitch_rate", modes, by_mode, in.segments);
  return html;
}

}  // namespace

std::string BuildReportHtml(const ReportInput& in) {
  const auto j = nlohmann::json::parse(in.experiment_json);
  const std::vector<std::string> modes = j["modes"].get<std::vector<std::string>>();
  const std::string baseline = j["baseline"].get<std::string>();
  const double x_end = in.segments.empty() ? 1.0 : in.segments.back().x_end;
  const RunsByMode by_mode = FinishedRunsByMode(in, modes);

  // The robot on each segment and every run's 3D replay, then the tables of the sets.
  std::string html = ReportHead(in);
  html += SegmentPictures(in);
  html += RunLinks(in);
  html += SetsTable(j, modes, baseline);
  html += CrossedTable(j, modes, baseline, in.segments);
  html += CriteriaTables(j, modes, baseline, in.segments);
  html += PhysicsTables(j, modes, in.segments);

  // The slope experiment (issue 12 item 5): its table, torque and CoT against slope angle, and
  // the sec 3.2 analysis along the stroke.
  if (j.contains("slopes")) {
    html += SlopeTable(j, modes);
    html += SlopeFigure(j, modes);
  }
  if (!in.strokes.empty()) {
    html += EllipsoidFigure(in.strokes, in.stroke_request, modes, in.stroke_leg);
  }

  // The figures along the course and on the phase plane.
  html += CotAndParametersFigure(in, modes, by_mode, x_end);
  html += RoughnessFigure(in, modes, by_mode, x_end);
  html += LimitCycleFigure(in, modes, by_mode);
  return html + RawResultsLink(in) + "</body></html>\n";
}

}  // namespace weaver::experiments
