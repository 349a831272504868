#include "weaver/experiments/odometry_report.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "weaver/experiments/report_charts.h"
#include "weaver/experiments/trajectory_error.h"

namespace weaver::experiments {

namespace {

/// The paper's OKVIS drift on the testbed (sec 6.1): 4 +- 1.9 % of distance travelled.
constexpr double kPaperDriftPct = 4.0;
constexpr double kPaperDriftStdPct = 1.9;
/// Points drawn per line at most (a 20 Hz log of a long run has thousands).
constexpr std::size_t kMaxPoints = 400;

double NumOf(const nlohmann::json& v) { return v.is_number() ? v.get<double>() : kNaN; }

/// "mean &plusmn; std" of a Spread block (aggregate.cc).
std::string MeanStdCell(const nlohmann::json& spread, int digits) {
  return Fmt(NumOf(spread["mean"]), digits) + " &plusmn; " + Fmt(NumOf(spread["std"]), digits);
}

/// One set's row of the odometry table, or a row saying it was not evaluated.
std::string OdometryRow(const std::string& mode, const nlohmann::json& o) {
  std::string html = "<tr><td>" + HtmlEscape(mode) + "</td><td>" +
                     HtmlEscape(o.value("source", std::string())) + "</td>";
  if (!o.value("evaluated", false)) {
    return html + "<td colspan='10' style='text-align:left'>navigation on ground truth: no " +
           "odometry error to report</td></tr>";
  }
  html += "<td>" + std::to_string(o["runs"].get<int>()) + "</td><td>" +
          Fmt(NumOf(o["distance_m"]["mean"]), 2) + "</td><td>" + MeanStdCell(o["drift_pct"], 2) +
          "</td><td>" + Fmt(NumOf(o["drift_pct"]["max"]), 2) + "</td><td>" +
          std::to_string(o["runs_above_paper_drift"].get<int>()) + "</td><td>" +
          MeanStdCell(o["drift_aligned_pct"], 2) + "</td><td>" + MeanStdCell(o["ate_m"], 3) +
          "</td><td>" + MeanStdCell(o["rpe_per_m"], 3) + "</td><td>" +
          MeanStdCell(o["yaw_drift_deg_per_m"], 2) + "</td><td>" +
          MeanStdCell(o["leg_velocity_forward_ratio"], 3) + "</td></tr>";
  return html;
}

/// Per set: drift, ATE, RPE and yaw drift, the legs' velocity factor against the truth
/// (leg_velocity_check.h: above 1 when the stance feet slip backwards), and the paper's OKVIS
/// row below.
std::string OdometryTable(const nlohmann::json& j, const std::vector<std::string>& modes) {
  std::string html =
      "<table><tr><th>set</th><th>source</th><th>runs</th><th>distance [m]</th>"
      "<th>drift [%]</th><th>drift max [%]</th><th>runs &gt; 4 %</th>"
      "<th>drift, aligned [%]</th><th>ATE [m]</th><th>RPE over 1 m [m/m]</th>"
      "<th>yaw drift [deg/m]</th><th>legs' forward speed / truth</th></tr>";
  for (const auto& mode : modes) {
    const auto& set = j["sets"][mode];
    if (set.contains("odometry")) html += OdometryRow(mode, set["odometry"]);
  }
  html += "<tr><td>paper (sec 6.1)</td><td>OKVIS</td><td>45</td><td>&ndash;</td><td>" +
          Fmt(kPaperDriftPct, 1) + " &plusmn; " + Fmt(kPaperDriftStdPct, 1) +
          "</td><td colspan='7'></td></tr>";
  return html + "</table>";
}

/// A polyline through (x, y), thinned to at most kMaxPoints points.
std::string Polyline(const PlotArea& a, const std::vector<double>& x, const std::vector<double>& y,
                     const std::string& color, const std::string& dash, double width) {
  if (x.empty()) return "";
  const std::size_t stride = std::max<std::size_t>(1, x.size() / kMaxPoints);
  std::string path;
  for (std::size_t i = 0; i < x.size(); i += stride) {
    path += (path.empty() ? "M" : "L") + Fmt(a.px(x[i]), 1) + "," + Fmt(a.py(y[i]), 1) + " ";
  }
  path += "L" + Fmt(a.px(x.back()), 1) + "," + Fmt(a.py(y.back()), 1);
  return "<path d='" + path + "' fill='none' stroke='" + color + "' stroke-width='" +
         Fmt(width, 1) + "'" + (dash.empty() ? "" : " stroke-dasharray='" + dash + "'") + "/>";
}

/// The chart's frame, four grid lines a side with their values, and the axis labels.
std::string Axes(const PlotArea& a, const std::string& x_label, const std::string& y_label) {
  std::string svg = "<rect x='" + Fmt(a.L, 0) + "' y='" + Fmt(a.T, 0) + "' width='" +
                    Fmt(a.W - a.L - a.R, 0) + "' height='" + Fmt(a.H - a.T - a.B, 0) +
                    "' fill='none' stroke='#999'/>";
  const auto digits = [](double span) { return span < 0.5 ? 3 : span < 5 ? 2 : 1; };
  for (int i = 0; i <= 4; ++i) {
    const double x = a.x_lo + (a.x_hi - a.x_lo) * i / 4;
    const double y = a.y_lo + (a.y_hi - a.y_lo) * i / 4;
    svg += "<line x1='" + Fmt(a.L, 0) + "' y1='" + Fmt(a.py(y), 1) + "' x2='" + Fmt(a.W - a.R, 0) +
           "' y2='" + Fmt(a.py(y), 1) + "' stroke='#eee'/><text x='" + Fmt(a.L - 3, 0) + "' y='" +
           Fmt(a.py(y) + 3, 1) + "' text-anchor='end'>" + Fmt(y, digits(a.y_hi - a.y_lo)) +
           "</text><text x='" + Fmt(a.px(x), 1) + "' y='" + Fmt(a.H - a.B + 12, 0) +
           "' text-anchor='middle'>" + Fmt(x, digits(a.x_hi - a.x_lo)) + "</text>";
  }
  svg += "<text x='" + Fmt(a.L + (a.W - a.L - a.R) / 2, 0) + "' y='" + Fmt(a.H - 4, 0) +
         "' text-anchor='middle' fill='#555'>" + HtmlEscape(x_label) + "</text>";
  svg += "<text transform='translate(11," + Fmt(a.T + (a.H - a.T - a.B) / 2, 0) +
         ") rotate(-90)' text-anchor='middle' fill='#555'>" + HtmlEscape(y_label) + "</text>";
  return svg;
}

std::string SvgOpen(double W, double H, const std::string& title) {
  return "<svg xmlns='http://www.w3.org/2000/svg' width='" + Fmt(W, 0) + "' height='" + Fmt(H, 0) +
         "' font-family='sans-serif' font-size='10'><text x='" + Fmt(W / 2, 0) +
         "' y='13' text-anchor='middle' font-size='11'>" + HtmlEscape(title) + "</text>";
}

/// Top view of one run: ground truth (grey) and estimate (the set's colour), x along the
/// course. Metres on both axes are equal unless the walk is too narrow for it; then the y
/// scale is stretched and the title says by how much.
std::string TopViewChart(const std::string& title, const std::string& color,
                         const TrajectoryPair& pair) {
  double x_lo = kInf, x_hi = -kInf, y_lo = kInf, y_hi = -kInf;
  for (const Trajectory* tr : {&pair.truth, &pair.estimate}) {
    for (const TrajectoryPose& p : *tr) {
      x_lo = std::min(x_lo, p.p.x());
      x_hi = std::max(x_hi, p.p.x());
      y_lo = std::min(y_lo, p.p.y());
      y_hi = std::max(y_hi, p.p.y());
    }
  }
  const double x_pad = std::max(0.05, 0.03 * (x_hi - x_lo));
  const double y_mid = 0.5 * (y_lo + y_hi), y_half = std::max(0.25, 0.6 * (y_hi - y_lo));
  const double W = 860, L = 46, R = 10, T = 20, B = 30;
  const double plot_w = W - L - R, metres_x = x_hi - x_lo + 2 * x_pad;
  const double equal_h = plot_w * 2 * y_half / metres_x;
  const double plot_h = std::clamp(equal_h, 120.0, 320.0);
  const double stretch = plot_h / equal_h;
  const PlotArea a{
      W, plot_h + T + B, L, R, T, B, x_lo - x_pad, x_hi + x_pad, y_mid - y_half, y_mid + y_half};
  const std::string full_title =
      std::abs(stretch - 1.0) < 0.01 ? title : title + " (y scale x" + Fmt(stretch, 1) + ")";
  std::string svg = SvgOpen(a.W, a.H, full_title) + Axes(a, "x [m]", "y [m]");
  std::vector<double> tx, ty, ex, ey;
  for (std::size_t i = 0; i < pair.truth.size(); ++i) {
    tx.push_back(pair.truth[i].p.x());
    ty.push_back(pair.truth[i].p.y());
    ex.push_back(pair.estimate[i].p.x());
    ey.push_back(pair.estimate[i].p.y());
  }
  svg += Polyline(a, tx, ty, "#999999", "", 2.0) + Polyline(a, ex, ey, color, "", 1.4);
  return svg + "</svg>";
}

/// Every run's start-anchored error over distance, with the paper's 4 % (dashed) and its one
/// standard deviation (dotted) as lines error = drift x distance.
std::string ErrorOverDistanceChart(const std::string& title, const std::string& color,
                                   const std::vector<TrajectoryPair>& pairs) {
  std::vector<std::vector<ErrorAtDistance>> curves;
  double d_max = 0.0, e_max = 0.0;
  for (const TrajectoryPair& pair : pairs) {
    curves.push_back(ErrorOverDistance(pair.estimate, pair.truth));
    for (const ErrorAtDistance& p : curves.back()) {
      d_max = std::max(d_max, p.distance_m);
      if (std::isfinite(p.error_m)) e_max = std::max(e_max, p.error_m);
    }
  }
  if (d_max <= 0.0) d_max = 1.0;
  e_max = std::max({e_max, 0.01, 0.01 * (kPaperDriftPct + kPaperDriftStdPct) * d_max}) * 1.08;
  const PlotArea a{430, 240, 52, 10, 20, 30, 0.0, d_max, 0.0, e_max};
  std::string svg = SvgOpen(a.W, a.H, title) + Axes(a, "distance travelled [m]", "error [m]");
  for (const auto& [pct, dash] : {std::pair<double, std::string>{kPaperDriftPct, "6,3"},
                                  {kPaperDriftPct - kPaperDriftStdPct, "2,3"},
                                  {kPaperDriftPct + kPaperDriftStdPct, "2,3"}}) {
    svg += Polyline(a, {0.0, d_max}, {0.0, 0.01 * pct * d_max}, "#888888", dash, 1.0);
  }
  for (const auto& curve : curves) {
    std::vector<double> d, e;
    for (const ErrorAtDistance& p : curve) {
      if (!std::isfinite(p.error_m)) continue;
      d.push_back(p.distance_m);
      e.push_back(p.error_m);
    }
    svg += Polyline(a, d, e, color, "", 1.3);
  }
  return svg + "</svg>";
}

/// The charts of one set: its first run from above, and every run's error over distance.
std::string SetCharts(const std::string& mode, const std::string& color,
                      const std::vector<ReportRun>& runs) {
  std::vector<TrajectoryPair> pairs;
  for (const ReportRun& r : runs) {
    if (r.mode != mode) continue;
    TrajectoryPair pair = TrajectoriesFromSeries(r.series);
    if (pair.truth.size() >= 2) pairs.push_back(std::move(pair));
  }
  if (pairs.empty())
    return "<p class='note'>" + HtmlEscape(mode) + ": no run has the est_* columns to draw.</p>";
  std::string html = "<h3>" + HtmlEscape(mode) + "</h3>";
  html += TopViewChart("(a) first run from above: ground truth (grey), estimate (colour)", color,
                       pairs.front());
  html += ErrorOverDistanceChart("(b) start-anchored error, " + std::to_string(pairs.size()) +
                                     " run(s); dashed 4 %, dotted 4 ± 1.9 %",
                                 color, pairs);
  return html;
}

}  // namespace

std::string OdometrySection(const nlohmann::json& j, const std::vector<std::string>& modes,
                            const std::vector<ReportRun>& runs) {
  std::string html = "<h2>Odometry: the navigation estimate against ground truth</h2>";
  const bool any = std::any_of(modes.begin(), modes.end(), [&](const std::string& m) {
    const auto& set = j["sets"][m];
    return set.contains("odometry") && set["odometry"].value("evaluated", false);
  });
  if (!any) {
    return html + "<p class='note'>Navigation on ground truth: no odometry error to report.</p>";
  }
  html +=
      "<p>Drift: final horizontal position error over the distance travelled, start-anchored "
      "(the estimator starts at the true pose), as the paper reports OKVIS (4 &plusmn; 1.9 % over "
      "45 testbed traversals, sec 6.1); \"aligned\": the same after the 4-DoF (translation + yaw) "
      "least-squares alignment of the whole trajectory. ATE: RMSE of position after that "
      "alignment; RPE: relative translation error of 1 m sub-trajectories per metre; yaw drift: "
      "|final yaw error| per metre (Zhang &amp; Scaramuzza, IROS 2018). Mean &plusmn; std over "
      "every evaluated run of a set, finished or not.</p>";
  html += OdometryTable(j, modes);
  for (std::size_t m = 0; m < modes.size(); ++m) {
    const auto& set = j["sets"][modes[m]];
    if (!set.contains("odometry") || !set["odometry"].value("evaluated", false)) continue;
    html += SetCharts(modes[m], kColors[m % kColors.size()], runs);
  }
  return html;
}

}  // namespace weaver::experiments
