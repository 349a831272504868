#include "weaver/experiments/slope_report.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "weaver/common/angles.h"
#include "weaver/experiments/report.h"  // HtmlEscape
#include "weaver/experiments/report_charts.h"

namespace weaver::experiments {

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace weaver::experiments
