#include "weaver/experiments/report_charts.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "weaver/common/angles.h"

namespace weaver::experiments {

namespace {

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

}  // namespace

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

}  // namespace weaver::experiments
