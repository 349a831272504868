#include "weaver/experiments/run_summary.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace weaver::experiments {

using nlohmann::json;

const char* OutcomeName(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kFinished:
      return "finished";
    case RunOutcome::kFell:
      return "fell";
    case RunOutcome::kTimeout:
      return "timeout";
    case RunOutcome::kFailed:
      return "failed";
  }
  return "failed";
}

namespace {

/// JSON has no NaN: unknown values are written as null.
json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double NumOr(const json& j, const char* key, double fallback = std::nan("")) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  return j[key].get<double>();
}

}  // namespace

std::string ToJson(const RunSummary& s) {
  json j;
  j["scenario"] = s.scenario;
  j["mode"] = s.mode;
  j["seed"] = s.seed;
  j["outcome"] = OutcomeName(s.outcome);
  j["finished"] = s.finished();
  j["fell"] = s.fell();
  j["message"] = s.message;
  j["time_s"] = Num(s.time_s);
  j["distance_m"] = Num(s.distance_m);
  j["cot_mean"] = Num(s.cot_mean);
  j["velocity_mean"] = Num(s.velocity_mean);
  j["odometry"] = {{"source", s.odometry_source}, {"drift_pct", Num(s.odometry_drift_pct)}};
  json segs = json::array();
  for (const auto& m : s.segments) {
    segs.push_back({{"name", m.name},
                    {"visited", m.visited},
                    {"crossed", m.crossed},
                    {"time_s", Num(m.time_s)},
                    {"distance_m", Num(m.distance_m)},
                    {"cot_mean", Num(m.cot_mean)},
                    {"var_roll", Num(m.var_roll)},
                    {"var_pitch", Num(m.var_pitch)},
                    {"r_e_mean", Num(m.r_e_mean)},
                    {"h_e_mean", Num(m.h_e_mean)},
                    {"r_p_mean", Num(m.r_p_mean)},
                    {"h_p_mean", Num(m.h_p_mean)},
                    {"c_virt_mean", Num(m.c_virt_mean)},
                    {"f_stride_mean", Num(m.f_stride_mean)},
                    {"h_stride_mean", Num(m.h_stride_mean)}});
  }
  j["segments"] = segs;
  json faults = json::object();
  for (const auto& [name, count] : s.faults) faults[name] = count;
  j["faults"] = faults;
  j["approximations"] = s.approximations;
  j["wall_time_s"] = Num(s.wall_time_s);
  return j.dump(2) + "\n";
}

RunSummary RunSummaryFromJson(const std::string& text) {
  const json j = json::parse(text);  // throws json::parse_error (a std::exception)
  RunSummary s;
  s.scenario = j.at("scenario").get<std::string>();
  s.mode = j.at("mode").get<std::string>();
  s.seed = j.at("seed").get<int>();
  const std::string outcome = j.value("outcome", "failed");
  for (RunOutcome o :
       {RunOutcome::kFinished, RunOutcome::kFell, RunOutcome::kTimeout, RunOutcome::kFailed}) {
    if (outcome == OutcomeName(o)) s.outcome = o;
  }
  s.message = j.value("message", "");
  s.time_s = NumOr(j, "time_s");
  s.distance_m = NumOr(j, "distance_m");
  s.cot_mean = NumOr(j, "cot_mean");
  s.velocity_mean = NumOr(j, "velocity_mean");
  if (j.contains("odometry")) {
    s.odometry_source = j["odometry"].value("source", "");
    s.odometry_drift_pct = NumOr(j["odometry"], "drift_pct");
  }
  for (const auto& m : j.at("segments")) {
    SegmentMetrics seg;
    seg.name = m.at("name").get<std::string>();
    seg.visited = m.value("visited", false);
    seg.crossed = m.value("crossed", false);
    seg.time_s = NumOr(m, "time_s");
    seg.distance_m = NumOr(m, "distance_m");
    seg.cot_mean = NumOr(m, "cot_mean");
    seg.var_roll = NumOr(m, "var_roll");
    seg.var_pitch = NumOr(m, "var_pitch");
    seg.r_e_mean = NumOr(m, "r_e_mean");
    seg.h_e_mean = NumOr(m, "h_e_mean");
    seg.r_p_mean = NumOr(m, "r_p_mean");
    seg.h_p_mean = NumOr(m, "h_p_mean");
    seg.c_virt_mean = NumOr(m, "c_virt_mean");
    seg.f_stride_mean = NumOr(m, "f_stride_mean");
    seg.h_stride_mean = NumOr(m, "h_stride_mean");
    s.segments.push_back(seg);
  }
  if (j.contains("faults")) {
    for (const auto& [name, count] : j["faults"].items()) s.faults.emplace_back(name, count);
  }
  if (j.contains("approximations")) {
    s.approximations = j["approximations"].get<std::vector<std::string>>();
  }
  s.wall_time_s = NumOr(j, "wall_time_s", 0.0);
  return s;
}

}  // namespace weaver::experiments
