#include "weaver/experiments/run_summary.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <type_traits>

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
    case RunOutcome::kStopped:
      return "stopped";
    case RunOutcome::kInterrupted:
      return "interrupted";
    case RunOutcome::kShortOfGoal:
      return "short_of_goal";
  }
  return "failed";
}

RunOutcome JudgeFinish(const Vec2& p_WB, const Vec2& goal_W, double acceptance_radius) {
  return (p_WB - goal_W).norm() <= acceptance_radius ? RunOutcome::kFinished
                                                     : RunOutcome::kShortOfGoal;
}

namespace {

/// JSON has no NaN: unknown values are written as null.
json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double NumOr(const json& j, const char* key, double fallback = std::nan("")) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  return j[key].get<double>();
}

json RelativeErrorToJson(const RelativeError& r) {
  return {{"length_m", Num(r.length_m)}, {"pairs", r.pairs},
          {"mean", Num(r.mean)},         {"median", Num(r.median)},
          {"max", Num(r.max)},           {"yaw_deg_per_m", Num(r.yaw_deg_per_m_mean)}};
}

RelativeError RelativeErrorFromJson(const json& j) {
  RelativeError r;
  r.length_m = NumOr(j, "length_m");
  r.pairs = j.value("pairs", 0);
  r.mean = NumOr(j, "mean");
  r.median = NumOr(j, "median");
  r.max = NumOr(j, "max");
  r.yaw_deg_per_m_mean = NumOr(j, "yaw_deg_per_m");
  return r;
}

// summary.json "odometry": drift_pct keeps its meaning (DESIGN.md); the rest is the
// evaluation of trajectory_error.h.
json OdometryToJson(const OdometrySummary& o) {
  const TrajectoryErrors& e = o.errors;
  json rpe_by_length = json::array();
  for (const RelativeError& r : e.rpe_by_length) rpe_by_length.push_back(RelativeErrorToJson(r));
  json j = {{"source", o.source},
            {"evaluated", o.evaluated},
            {"alignment", "posyaw"},
            {"samples", e.samples},
            {"distance_m", Num(e.distance_m)},
            {"drift_pct", Num(e.drift_pct)},
            {"drift_aligned_pct", Num(e.drift_aligned_pct)},
            {"final_error_m", Num(e.final_error_m)},
            {"ate_m", Num(e.ate_m)},
            {"ate_yaw_deg", Num(e.ate_yaw_deg)},
            {"ate_se3_m", Num(e.ate_se3_m)},
            {"ate_start_m", Num(e.ate_start_m)},
            {"yaw_drift_deg", Num(e.yaw_drift_deg)},
            {"yaw_drift_deg_per_m", Num(e.yaw_drift_deg_per_m)},
            {"rpe_per_m", RelativeErrorToJson(e.rpe_1m)},
            {"rpe_by_length", rpe_by_length}};
  if (!o.note.empty()) j["note"] = o.note;
  if (o.front_end.present) {
    json f = json::object();
    VioFrontEndSummary::VisitFields(o.front_end, [&f](const char* name, const auto& value) {
      if constexpr (std::is_floating_point_v<std::decay_t<decltype(value)>>) {
        f[name] = Num(value);
      } else {
        f[name] = value;
      }
    });
    j["front_end"] = f;
  }
  return j;
}

OdometrySummary OdometryFromJson(const json& j) {
  OdometrySummary o;
  TrajectoryErrors& e = o.errors;
  o.source = j.value("source", "");
  // Summaries from before the evaluation have drift_pct only, measured unless on ground truth.
  o.evaluated = j.value("evaluated", o.source != "ground-truth");
  o.note = j.value("note", "");
  if (j.contains("front_end")) {
    const json& f = j["front_end"];
    o.front_end.present = true;
    VioFrontEndSummary::VisitFields(o.front_end, [&f](const char* name, auto& value) {
      using T = std::decay_t<decltype(value)>;
      if constexpr (std::is_floating_point_v<T>) {
        value = NumOr(f, name);
      } else {
        value = f.value(name, T{0});
      }
    });
  }
  e.samples = j.value("samples", 0);
  e.distance_m = NumOr(j, "distance_m");
  e.drift_pct = NumOr(j, "drift_pct");
  e.drift_aligned_pct = NumOr(j, "drift_aligned_pct");
  e.final_error_m = NumOr(j, "final_error_m");
  e.ate_m = NumOr(j, "ate_m");
  e.ate_yaw_deg = NumOr(j, "ate_yaw_deg");
  e.ate_se3_m = NumOr(j, "ate_se3_m");
  e.ate_start_m = NumOr(j, "ate_start_m");
  e.yaw_drift_deg = NumOr(j, "yaw_drift_deg");
  e.yaw_drift_deg_per_m = NumOr(j, "yaw_drift_deg_per_m");
  if (j.contains("rpe_per_m")) e.rpe_1m = RelativeErrorFromJson(j["rpe_per_m"]);
  if (j.contains("rpe_by_length")) {
    for (const auto& r : j["rpe_by_length"]) e.rpe_by_length.push_back(RelativeErrorFromJson(r));
  }
  return o;
}

// An object of the fields of `fields` (a struct with a static VisitFields).
template <class T>
json FieldsToJson(const T& fields) {
  json out = json::object();
  T::VisitFields(fields, [&out](const char* name, double value) { out[name] = Num(value); });
  return out;
}

// Reads the fields of `fields` from `j`; a missing key reads as `missing`.
template <class T>
void FieldsFromJson(const json& j, double missing, T& fields) {
  T::VisitFields(fields, [&](const char* name, double& value) { value = NumOr(j, name, missing); });
}

json PhysicsToJson(const SegmentPhysics& p) {
  json torque = json::object();
  for (std::size_t i = 0; i < kJointsPerLeg; ++i) {
    const JointTorque& t = p.torque_by_joint[i];
    torque[kJointNames[i]] = {{"mean", Num(t.mean)}, {"rms", Num(t.rms)}, {"peak", Num(t.peak)}};
  }
  return {{"name", p.name},
          {"toe_strikes", p.toe_strikes},
          {"stumbles", p.stumbles},
          {"overload_trips", p.overload_trips},
          {"stance_slip_m", Num(p.stance_slip_m)},
          {"slip_speed", Num(p.slip_speed)},
          {"torque_limit_share", Num(p.torque_limit_share)},
          {"joint_torque_rms", Num(p.joint_torque_rms)},
          {"speed_lost", Num(p.speed_lost)},
          {"distance_m", Num(p.distance_m)},
          {"time_s", Num(p.time_s)},
          {"stance_time_s", Num(p.stance_time_s)},
          {"contact_timing", FieldsToJson(p.contact_timing)},
          {"cone_use", FieldsToJson(p.cone_use)},
          {"torque_by_joint", torque},
          {"power_w", FieldsToJson(p.power_w)}};
}

SegmentPhysics PhysicsFromJson(const json& j) {
  SegmentPhysics p;
  p.name = j.value("name", "");
  p.toe_strikes = j.value("toe_strikes", 0);
  p.stumbles = j.value("stumbles", 0);
  p.overload_trips = j.value("overload_trips", 0);
  p.stance_slip_m = NumOr(j, "stance_slip_m");
  p.slip_speed = NumOr(j, "slip_speed");
  p.torque_limit_share = NumOr(j, "torque_limit_share");
  p.joint_torque_rms = NumOr(j, "joint_torque_rms", 0.0);
  p.speed_lost = NumOr(j, "speed_lost");
  p.distance_m = NumOr(j, "distance_m");
  p.time_s = NumOr(j, "time_s", 0.0);
  p.stance_time_s = NumOr(j, "stance_time_s", 0.0);
  // Summaries written before the contact timing have none (zeros).
  if (j.contains("contact_timing")) FieldsFromJson(j["contact_timing"], 0.0, p.contact_timing);
  // Summaries written before the friction use have none (zeros).
  if (j.contains("cone_use")) FieldsFromJson(j["cone_use"], 0.0, p.cone_use);
  // Summaries written before issue 12's per-joint torques have none (zeros).
  if (j.contains("torque_by_joint")) {
    for (std::size_t i = 0; i < kJointsPerLeg; ++i) {
      if (!j["torque_by_joint"].contains(kJointNames[i])) continue;
      const json& t = j["torque_by_joint"][kJointNames[i]];
      p.torque_by_joint[i] = {NumOr(t, "mean", 0.0), NumOr(t, "rms", 0.0), NumOr(t, "peak", 0.0)};
    }
  }
  if (j.contains("power_w")) FieldsFromJson(j["power_w"], std::nan(""), p.power_w);
  return p;
}

}  // namespace

namespace {

json InjectedFaultsToJson(const std::vector<InjectedFaultSummary>& faults) {
  json injected = json::array();
  for (const auto& f : faults) {
    injected.push_back({{"kind", f.kind},
                        {"segment", f.segment},
                        {"target", f.target},
                        {"magnitude", Num(f.magnitude)},
                        {"duration_s", Num(f.duration_s)},
                        {"started_s", Num(f.started_s)},
                        {"ended_s", Num(f.ended_s)},
                        {"detected", f.detected},
                        {"detected_as", f.detected_as},
                        {"reaction_s", Num(f.reaction_s)},
                        {"response", f.response},
                        {"response_s", Num(f.response_s)},
                        {"mandates_stop", f.mandates_stop}});
  }
  return injected;
}

json SegmentMetricsToJson(const SegmentMetrics& m) {
  return {{"name", m.name},
          {"visited", m.visited},
          {"crossed", m.crossed},
          {"time_s", Num(m.time_s)},
          {"distance_m", Num(m.distance_m)},
          {"cot_mean", Num(m.cot_mean)},
          {"var_roll", Num(m.var_roll)},
          {"var_pitch", Num(m.var_pitch)},
          {"nesm_mean", Num(m.nesm_mean)},
          {"nesm_min", Num(m.nesm_min)},
          {"r_e_mean", Num(m.r_e_mean)},
          {"h_e_mean", Num(m.h_e_mean)},
          {"r_p_mean", Num(m.r_p_mean)},
          {"h_p_mean", Num(m.h_p_mean)},
          {"c_virt_mean", Num(m.c_virt_mean)},
          {"f_stride_mean", Num(m.f_stride_mean)},
          {"h_stride_mean", Num(m.h_stride_mean)}};
}

SegmentMetrics SegmentMetricsFromJson(const json& m) {
  SegmentMetrics seg;
  seg.name = m.at("name").get<std::string>();
  seg.visited = m.value("visited", false);
  seg.crossed = m.value("crossed", false);
  seg.time_s = NumOr(m, "time_s");
  seg.distance_m = NumOr(m, "distance_m");
  seg.cot_mean = NumOr(m, "cot_mean");
  seg.var_roll = NumOr(m, "var_roll");
  seg.var_pitch = NumOr(m, "var_pitch");
  seg.nesm_mean = NumOr(m, "nesm_mean");
  seg.nesm_min = NumOr(m, "nesm_min");
  seg.r_e_mean = NumOr(m, "r_e_mean");
  seg.h_e_mean = NumOr(m, "h_e_mean");
  seg.r_p_mean = NumOr(m, "r_p_mean");
  seg.h_p_mean = NumOr(m, "h_p_mean");
  seg.c_virt_mean = NumOr(m, "c_virt_mean");
  seg.f_stride_mean = NumOr(m, "f_stride_mean");
  seg.h_stride_mean = NumOr(m, "h_stride_mean");
  return seg;
}

json AlignmentToJson(const AlignmentSummary& a) {
  return {{"foot_orientation", a.foot_orientation},
          {"stance_ticks", a.stance_ticks},
          {"fallback_ticks", a.fallback_ticks},
          {"fallback_pct", Num(a.fallback_pct())}};
}

AlignmentSummary AlignmentFromJson(const json& a) {
  AlignmentSummary s;
  s.foot_orientation = a.value("foot_orientation", "");
  s.stance_ticks = a.value("stance_ticks", std::uint64_t{0});
  s.fallback_ticks = a.value("fallback_ticks", std::uint64_t{0});
  return s;
}

json FaultEventsToJson(const std::vector<FaultEventSummary>& events) {
  json out = json::array();
  for (const auto& e : events) {
    out.push_back({{"detection", e.detection},
                   {"response", e.response},
                   {"t_s", Num(e.t_s)},
                   {"where", e.where}});
  }
  return out;
}

InjectedFaultSummary InjectedFaultFromJson(const json& f) {
  InjectedFaultSummary x;
  x.kind = f.value("kind", "");
  x.segment = f.value("segment", "");
  x.target = f.value("target", 0);
  x.magnitude = NumOr(f, "magnitude");
  x.duration_s = NumOr(f, "duration_s");
  x.started_s = NumOr(f, "started_s");
  x.ended_s = NumOr(f, "ended_s");
  x.detected = f.value("detected", false);
  x.detected_as = f.value("detected_as", "");
  x.reaction_s = NumOr(f, "reaction_s");
  x.response = f.value("response", "");
  x.response_s = NumOr(f, "response_s", -1.0);
  x.mandates_stop = f.value("mandates_stop", false);
  return x;
}

// The run's identity and outcome: scenario, mode, seeds, outcome and its message.
void ReadIdentity(const json& j, RunSummary* s) {
  s->scenario = j.at("scenario").get<std::string>();
  s->mode = j.at("mode").get<std::string>();
  s->seed = j.at("seed").get<int>();
  if (j.contains("terrain")) {
    s->terrain_seed = j["terrain"].value("seed", 0u);
    s->terrain_from_run_seed = j["terrain"].value("drawn_by", "") == "run seed";
  }
  const std::string outcome = j.value("outcome", "failed");
  for (RunOutcome o :
       {RunOutcome::kFinished, RunOutcome::kFell, RunOutcome::kTimeout, RunOutcome::kFailed,
        RunOutcome::kStopped, RunOutcome::kInterrupted, RunOutcome::kShortOfGoal}) {
    if (outcome == OutcomeName(o)) s->outcome = o;
  }
  s->message = j.value("message", "");
}

// Fault counts, the supervisor's events, the injected faults and the safe stop.
void ReadFaults(const json& j, RunSummary* s) {
  if (j.contains("faults")) {
    for (const auto& [name, count] : j["faults"].items()) s->faults.emplace_back(name, count);
  }
  if (j.contains("fault_events")) {
    for (const auto& e : j["fault_events"]) {
      s->fault_events.push_back({e.value("detection", ""), e.value("response", ""), NumOr(e, "t_s"),
                                 e.value("where", -1)});
    }
  }
  if (j.contains("injected_faults")) {
    for (const auto& f : j["injected_faults"])
      s->injected_faults.push_back(InjectedFaultFromJson(f));
  }
  if (j.contains("safe_stop") && j["safe_stop"].is_object()) {
    s->safe_stop_reason = j["safe_stop"].value("reason", "");
    s->safe_stop_s = NumOr(j["safe_stop"], "t_s");
  }
}

}  // namespace

std::string InjectedFaultsJson(const std::vector<InjectedFaultSummary>& faults) {
  return InjectedFaultsToJson(faults).dump();
}

std::string ToJson(const RunSummary& s) {
  json j;
  j["scenario"] = s.scenario;
  j["mode"] = s.mode;
  j["seed"] = s.seed;
  j["terrain"] = {{"seed", s.terrain_seed},
                  {"drawn_by", s.terrain_from_run_seed ? "run seed" : "scenario (fixed)"}};
  j["outcome"] = OutcomeName(s.outcome);
  j["finished"] = s.finished();
  j["fell"] = s.fell();
  j["message"] = s.message;
  j["time_s"] = Num(s.time_s);
  j["distance_m"] = Num(s.distance_m);
  j["cot_mean"] = Num(s.cot_mean);
  j["velocity_mean"] = Num(s.velocity_mean);
  j["odometry"] = OdometryToJson(s.odometry);
  json segs = json::array();
  for (const auto& m : s.segments) segs.push_back(SegmentMetricsToJson(m));
  j["segments"] = segs;
  if (!s.physics.empty()) {
    json phys = json::array();
    for (const auto& p : s.physics) phys.push_back(PhysicsToJson(p));
    j["physics"] = {{"segments", phys}, {"total", PhysicsToJson(s.physics_total)}};
  }
  j["alignment"] = AlignmentToJson(s.alignment);
  json faults = json::object();
  for (const auto& [name, count] : s.faults) faults[name] = count;
  j["faults"] = faults;
  j["fault_events"] = FaultEventsToJson(s.fault_events);
  j["injected_faults"] = InjectedFaultsToJson(s.injected_faults);
  j["safe_stop"] = s.safe_stop_reason.empty()
                       ? json(nullptr)
                       : json{{"reason", s.safe_stop_reason}, {"t_s", Num(s.safe_stop_s)}};
  j["approximations"] = s.approximations;
  if (s.stones.count > 0) {
    j["stones"] = {{"count", s.stones.count},
                   {"asleep_share", Num(s.stones.asleep_share)},
                   {"sleeps", s.stones.sleeps},
                   {"wakes", s.stones.wakes}};
  }
  j["wall_time_s"] = Num(s.wall_time_s);
  return j.dump(2) + "\n";
}

RunSummary RunSummaryFromJson(const std::string& text) {
  const json j = json::parse(text);  // throws json::parse_error (a std::exception)
  RunSummary s;
  ReadIdentity(j, &s);
  if (j.contains("alignment")) s.alignment = AlignmentFromJson(j["alignment"]);
  s.time_s = NumOr(j, "time_s");
  s.distance_m = NumOr(j, "distance_m");
  s.cot_mean = NumOr(j, "cot_mean");
  s.velocity_mean = NumOr(j, "velocity_mean");
  if (j.contains("odometry")) s.odometry = OdometryFromJson(j["odometry"]);
  for (const auto& m : j.at("segments")) s.segments.push_back(SegmentMetricsFromJson(m));
  if (j.contains("physics")) {
    for (const auto& p : j["physics"].at("segments")) s.physics.push_back(PhysicsFromJson(p));
    s.physics_total = PhysicsFromJson(j["physics"].at("total"));
  }
  ReadFaults(j, &s);
  if (j.contains("approximations")) {
    s.approximations = j["approximations"].get<std::vector<std::string>>();
  }
  if (j.contains("stones")) {
    const json& st = j["stones"];
    s.stones.count = st.value("count", 0);
    s.stones.asleep_share = NumOr(st, "asleep_share");
    s.stones.sleeps = st.value("sleeps", std::uint64_t{0});
    s.stones.wakes = st.value("wakes", std::uint64_t{0});
  }
  s.wall_time_s = NumOr(j, "wall_time_s", 0.0);
  return s;
}

}  // namespace weaver::experiments
