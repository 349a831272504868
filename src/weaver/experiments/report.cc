#include "weaver/experiments/report.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>

#include "weaver/experiments/base64.h"
#include "weaver/experiments/odometry_report.h"
#include "weaver/experiments/report_charts.h"
#include "weaver/experiments/slope_report.h"

namespace weaver::experiments {

namespace {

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

/// Per set, the simulator diagnostics and the power breakdown of every segment and of the
/// whole course (experiment.json sets.MODE.physics; criteria in sim/diagnostics.h).
std::string PhysicsTables(const nlohmann::json& j, const std::vector<std::string>& modes,
                          const std::vector<SegmentSpan>& segments) {
  auto num = [](const nlohmann::json& v) { return v.is_null() ? kNaN : v.get<double>(); };
  std::string html =
      "<h2>Why a set costs what it costs: simulator diagnostics and power per segment</h2>"
      "<p>Over every run of the set (finished or not): toe strikes and stumbles per metre of "
      "progress, mean slip speed of stance feet, share of servo time at the torque limit, "
      "overload trips, speed lost against the nominal speed of (9), contact out of the gait's "
      "schedule (early touchdown: share of swing time in the swing's second half with the foot "
      "on the ground; early lift-off: share of stance time in the stance's second half without "
      "contact), the share of the stance slip made with the foot at the edge of Coulomb's "
      "friction cone (sliding; the rest is creep of the soft contacts inside it), and the mean "
      "power of each term [W]. Ground truth from the simulator, not "
      "available on the robot.</p>";
  for (const auto& mode : modes) {
    if (!j["sets"].contains(mode) || !j["sets"][mode].contains("physics")) continue;
    const auto& phys = j["sets"][mode]["physics"];
    html += "<h3>" + HtmlEscape(mode) +
            "</h3><table><tr><th>segment</th><th>toe strikes/m</th><th>stumbles/m</th>"
            "<th>slip [mm/s]</th><th>at torque limit [%]</th><th>joint torque RMS [N m]</th>"
            "<th>trips</th>"
            "<th>speed lost [%]</th><th>early touchdown [%]</th><th>early lift-off [%]</th>"
            "<th>slip at cone edge [%]</th><th>PCs</th><th>periph.</th><th>servo standby</th>"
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
      const nlohmann::json timing = p.value("contact_timing", nlohmann::json::object());
      for (const char* share : {"early_touchdown", "early_liftoff"}) {
        html +=
            "<td>" + Fmt(timing.contains(share) ? 100.0 * num(timing[share]) : kNaN, 1) + "</td>";
      }
      const nlohmann::json cone = p.value("cone_use", nlohmann::json::object());
      html += "<td>" + Fmt(cone.contains("edge_slip") ? 100.0 * num(cone["edge_slip"]) : kNaN, 1) +
              "</td>";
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
    const auto& r = j["reductions"][mode]["segments"];
    html += "<h2>Performance criteria: " + HtmlEscape(mode) + " vs " + HtmlEscape(baseline) +
            " (Tables 3/4 style)</h2>";
    // The criteria are means over finished runs (the paper's traversals); say so instead of
    // drawing a table of dashes when a set has none.
    bool any = false;
    for (const auto& seg : segments) {
      any = any || (r.contains(seg.name) && r[seg.name]["cot_pct"].is_number());
    }
    if (!any) {
      html +=
          "<p>Not computed: the criteria compare finished runs, as the paper's traversals, and " +
          HtmlEscape(mode) + " or " + HtmlEscape(baseline) +
          " has none. Where there is one, the table of segments crossed compares every run "
          "that crossed a segment.</p>";
      continue;
    }
    html +=
        "<table><tr><th>segment</th><th>CoT reduction [%]</th>"
        "<th>S<sub>roll</sub> [%]</th><th>S<sub>pitch</sub> [%]</th></tr>";
    for (const auto& seg : segments) {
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
  html += OdometrySection(j, modes, in.runs);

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
