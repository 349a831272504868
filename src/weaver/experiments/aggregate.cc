#include "weaver/experiments/aggregate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "weaver/experiments/metrics.h"
#include "weaver/experiments/slope_table.h"

namespace weaver::experiments {

using nlohmann::json;

namespace {

json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Runs of one mode that finished the course.
std::vector<const RunSummary*> FinishedRuns(const std::vector<RunRecord>& runs,
                                            const std::string& mode) {
  std::vector<const RunSummary*> out;
  for (const auto& r : runs) {
    if (r.mode == mode && r.summary && r.summary->finished()) out.push_back(&*r.summary);
  }
  return out;
}

const SegmentMetrics* FindSegment(const RunSummary& s, const std::string& name) {
  for (const auto& m : s.segments) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::vector<std::string> SegmentNames(const std::vector<RunRecord>& runs) {
  std::vector<std::string> names;
  for (const auto& r : runs) {
    if (!r.summary) continue;
    for (const auto& m : r.summary->segments) {
      if (std::find(names.begin(), names.end(), m.name) == names.end()) names.push_back(m.name);
    }
  }
  return names;
}

struct SegmentStats {
  MeanStd cot, var_roll, var_pitch;
};

SegmentStats StatsOf(const std::vector<const RunSummary*>& runs, const std::string& name) {
  std::vector<double> cot, vr, vp;
  for (const RunSummary* s : runs) {
    const SegmentMetrics* m = FindSegment(*s, name);
    if (m == nullptr || !m->visited) continue;
    cot.push_back(m->cot_mean);
    vr.push_back(m->var_roll);
    vp.push_back(m->var_pitch);
  }
  return {ComputeMeanStd(cot), ComputeMeanStd(vr), ComputeMeanStd(vp)};
}

/// Segment `name` over every run of a set that crossed it, finished or not (issue 12: on the
/// slopes course a run stuck on the steepest ramp still measured the others): CoT, joint torque
/// RMS and copper loss, mean and standard deviation over those runs.
json CrossedStats(const std::vector<RunRecord>& runs, const std::string& mode,
                  const std::string& name) {
  std::vector<double> cot, torque, copper;
  for (const auto& r : runs) {
    if (r.mode != mode || !r.summary) continue;
    const SegmentMetrics* m = FindSegment(*r.summary, name);
    if (m == nullptr || !m->crossed) continue;
    cot.push_back(m->cot_mean);
    for (const SegmentPhysics& p : r.summary->physics) {
      if (p.name != name) continue;
      torque.push_back(p.joint_torque_rms);
      copper.push_back(p.power_w.copper);
    }
  }
  const MeanStd c = ComputeMeanStd(cot), t = ComputeMeanStd(torque), w = ComputeMeanStd(copper);
  return {{"runs", c.count},
          {"cot_mean", Num(c.mean)},
          {"cot_std", Num(c.std)},
          {"joint_torque_rms", Num(t.mean)},
          {"joint_torque_rms_std", Num(t.std)},
          {"copper_w", Num(w.mean)},
          {"copper_w_std", Num(w.std)}};
}

/// Simulator diagnostics of segment `name` ("total": the whole run) over every run of a set that
/// wrote a summary, finished or not (a stalled run shows why it stalled): counts per metre of
/// progress over all runs, shares and power terms as means over runs.
json PhysicsStats(const std::vector<RunRecord>& runs, const std::string& mode,
                  const std::string& name) {
  double distance = 0.0, toe = 0.0, stumbles = 0.0;
  int trips = 0;
  std::vector<double> slip, limit, torque, lost;
  std::map<std::string, std::vector<double>> timing, cone, power;  // per field of the structs
  for (const auto& r : runs) {
    if (r.mode != mode || !r.summary || r.summary->physics.empty()) continue;
    const SegmentPhysics* p = name == "total" ? &r.summary->physics_total : nullptr;
    for (const auto& seg : r.summary->physics) {
      if (p == nullptr && seg.name == name) p = &seg;
    }
    if (p == nullptr || (p->distance_m <= 0.0 && p->toe_strikes == 0 && p->stumbles == 0)) continue;
    distance += std::max(p->distance_m, 0.0);
    toe += p->toe_strikes;
    stumbles += p->stumbles;
    trips += p->overload_trips;
    slip.push_back(p->slip_speed);
    limit.push_back(p->torque_limit_share);
    torque.push_back(p->joint_torque_rms);
    lost.push_back(p->speed_lost);
    ContactTiming::VisitFields(p->contact_timing,
                               [&](const char* key, double v) { timing[key].push_back(v); });
    ConeUse::VisitFields(p->cone_use, [&](const char* key, double v) { cone[key].push_back(v); });
    PowerTerms::VisitFields(p->power_w,
                            [&](const char* key, double v) { power[key].push_back(v); });
  }
  if (slip.empty()) return nullptr;
  const double per_m = distance > 0.0 ? 1.0 / distance : std::nan("");
  // Means over runs, field by field.
  const auto means = [](std::map<std::string, std::vector<double>>& by_key) {
    json out = json::object();
    for (auto& [key, values] : by_key) out[key] = Num(ComputeMeanStd(values).mean);
    return out;
  };
  return {{"runs", static_cast<int>(slip.size())},
          {"toe_strikes_per_m", Num(toe * per_m)},
          {"stumbles_per_m", Num(stumbles * per_m)},
          {"overload_trips", trips},
          {"slip_speed", Num(ComputeMeanStd(slip).mean)},
          {"torque_limit_share", Num(ComputeMeanStd(limit).mean)},
          {"joint_torque_rms", Num(ComputeMeanStd(torque).mean)},
          {"joint_torque_rms_std", Num(ComputeMeanStd(torque).std)},
          {"speed_lost", Num(ComputeMeanStd(lost).mean)},
          {"contact_timing", means(timing)},
          {"cone_use", means(cone)},
          {"power_w", means(power)}};
}

/// Per-segment statistics of one mode's finished runs, keyed by segment name.
using ModeSegmentStats = std::map<std::string, SegmentStats>;

/// Adds how many runs of `mode` were attempted, fell, failed and stopped short of the goal
/// by their estimate to `set`.
void AddRunCounts(const std::vector<RunRecord>& runs, const std::string& mode, json& set) {
  int attempted = 0, fell = 0, failed = 0, short_of_goal = 0;
  for (const auto& r : runs) {
    if (r.mode != mode) continue;
    ++attempted;
    if (!r.summary || r.summary->outcome == RunOutcome::kFailed) ++failed;
    if (r.summary && r.summary->fell()) ++fell;
    if (r.summary && r.summary->outcome == RunOutcome::kShortOfGoal) ++short_of_goal;
  }
  set["attempted"] = attempted;
  set["fell"] = fell;
  set["failed"] = failed;
  set["short_of_goal"] = short_of_goal;
}

/// How often the aligned foot orientation was out of reach on a stance leg, over all runs.
json AlignmentFallback(const std::vector<RunRecord>& runs, const std::string& mode) {
  std::vector<double> fallback;
  for (const auto& r : runs) {
    if (r.mode == mode && r.summary && r.summary->alignment.stance_ticks > 0) {
      fallback.push_back(r.summary->alignment.fallback_pct());
    }
  }
  const MeanStd fb = ComputeMeanStd(fallback);
  return {{"mean", Num(fb.mean)}, {"std", Num(fb.std)}, {"runs", fb.count}};
}

/// The paper's OKVIS drift on the testbed, 4 +- 1.9 % of distance travelled over 45 traversals
/// (sec 6.1): runs above its mean are counted.
constexpr double kPaperDriftPct = 4.0;
constexpr double kPaperDriftStdPct = 1.9;

/// Mean, sample std, min and max of the finite values; nulls without any.
json Spread(const std::vector<double>& values) {
  const MeanStd ms = ComputeMeanStd(values);
  double lo = kInf, hi = -kInf;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {{"mean", Num(ms.mean)}, {"std", Num(ms.std)}, {"min", Num(lo)}, {"max", Num(hi)}};
}

/// The odometry figures of a set's runs (summary.json "odometry", trajectory_error.h), over every
/// run that wrote a summary with an evaluated odometry, finished or not.
json OdometryStats(const std::vector<RunRecord>& runs, const std::string& mode) {
  std::vector<double> drift, aligned, ate, ate_yaw, rpe, rpe_max, yaw, yaw_per_m, distance;
  std::vector<double> leg_ratio, leg_rms_forward, leg_rms_lateral;  // leg_velocity_check.h
  std::vector<double> leg_bias, leg_bias_estimate;  // measured and estimated, forward
  std::string source;
  int above = 0;
  for (const auto& r : runs) {
    if (r.mode != mode || !r.summary) continue;
    const OdometrySummary& o = r.summary->odometry;
    source = source.empty() || source == o.source ? o.source : "mixed";
    if (!o.evaluated) continue;
    const TrajectoryErrors& e = o.errors;
    drift.push_back(e.drift_pct);
    aligned.push_back(e.drift_aligned_pct);
    ate.push_back(e.ate_m);
    ate_yaw.push_back(e.ate_yaw_deg);
    rpe.push_back(e.rpe_1m.mean);
    rpe_max.push_back(e.rpe_1m.max);
    yaw.push_back(std::abs(e.yaw_drift_deg));
    yaw_per_m.push_back(e.yaw_drift_deg_per_m);
    distance.push_back(e.distance_m);
    if (e.drift_pct > kPaperDriftPct) ++above;
    if (o.front_end.leg_velocity_checked > 0) {
      leg_ratio.push_back(o.front_end.leg_velocity_forward_ratio);
      leg_rms_forward.push_back(o.front_end.leg_velocity_rms_forward);
      leg_rms_lateral.push_back(o.front_end.leg_velocity_rms_lateral);
      leg_bias.push_back(o.front_end.leg_velocity_bias_forward);
      leg_bias_estimate.push_back(o.front_end.leg_bias_estimate_forward);
    }
  }
  return {{"source", source},
          {"evaluated", !drift.empty()},
          {"runs", static_cast<int>(drift.size())},
          {"drift_pct", Spread(drift)},
          {"drift_aligned_pct", Spread(aligned)},
          {"ate_m", Spread(ate)},
          {"ate_yaw_deg", Spread(ate_yaw)},
          {"rpe_per_m", Spread(rpe)},
          {"rpe_per_m_max", Spread(rpe_max)},
          {"yaw_drift_abs_deg", Spread(yaw)},
          {"yaw_drift_deg_per_m", Spread(yaw_per_m)},
          {"distance_m", Spread(distance)},
          {"runs_above_paper_drift", above},
          {"leg_velocity_forward_ratio", Spread(leg_ratio)},
          {"leg_velocity_rms_forward_mps", Spread(leg_rms_forward)},
          {"leg_velocity_rms_lateral_mps", Spread(leg_rms_lateral)},
          {"leg_velocity_bias_forward_mps", Spread(leg_bias)},
          {"leg_bias_estimate_forward_mps", Spread(leg_bias_estimate)},
          {"paper_drift_pct", {{"mean", kPaperDriftPct}, {"std", kPaperDriftStdPct}}}};
}

/// The "segments", "physics" and "crossed" blocks of one mode's set; fills `stats` with the
/// per-segment statistics the reductions need.
void AddSegmentBlocks(const std::vector<RunRecord>& runs, const std::string& mode,
                      const std::vector<const RunSummary*>& finished,
                      const std::vector<std::string>& segment_names, ModeSegmentStats& stats,
                      json& set) {
  json segs = json::object();
  for (const auto& name : segment_names) {
    const SegmentStats st = StatsOf(finished, name);
    stats[name] = st;
    segs[name] = {{"cot_mean", Num(st.cot.mean)},
                  {"cot_std", Num(st.cot.std)},
                  {"var_roll", Num(st.var_roll.mean)},
                  {"var_pitch", Num(st.var_pitch.mean)}};
  }
  set["segments"] = segs;
  json physics = json::object();
  for (const auto& name : segment_names) physics[name] = PhysicsStats(runs, mode, name);
  physics["total"] = PhysicsStats(runs, mode, "total");
  set["physics"] = physics;
  json crossed = json::object();
  for (const auto& name : segment_names) crossed[name] = CrossedStats(runs, mode, name);
  set["crossed"] = crossed;
}

/// The summary of one mode ("set"): CoT, velocity, run counts, per-segment blocks and the
/// alignment fallback rate.
json ModeSet(const std::vector<RunRecord>& runs, const std::string& mode,
             const std::vector<std::string>& segment_names, ModeSegmentStats& stats) {
  const auto finished = FinishedRuns(runs, mode);
  std::vector<double> cots, velocities;
  for (const RunSummary* s : finished) {
    cots.push_back(s->cot_mean);
    velocities.push_back(s->velocity_mean);
  }
  const MeanStd cot = ComputeMeanStd(cots);
  json set;
  set["cot_mean"] = Num(cot.mean);
  set["cot_std"] = Num(cot.std);
  // Standard error of the mean CoT (sample standard deviation / sqrt(n)).
  set["cot_se"] =
      Num(cot.count > 1 ? cot.std / std::sqrt(static_cast<double>(cot.count)) : std::nan(""));
  set["velocity_mean"] = Num(ComputeMeanStd(velocities).mean);
  set["finished"] = static_cast<int>(finished.size());
  AddRunCounts(runs, mode, set);
  AddSegmentBlocks(runs, mode, finished, segment_names, stats, set);
  set["alignment_fallback_pct"] = AlignmentFallback(runs, mode);
  set["odometry"] = OdometryStats(runs, mode);
  return set;
}

/// Per-segment reductions of `mode` against the baseline; S by (24) computed per run against
/// the baseline's mean variance and then averaged over runs (Appendix B: "the mean of the 15
/// runs").
json SegmentReductions(const std::vector<RunRecord>& runs, const std::string& mode,
                       const std::vector<std::string>& segment_names,
                       const ModeSegmentStats& base_stats, const ModeSegmentStats& own_stats) {
  json segs = json::object();
  const auto finished = FinishedRuns(runs, mode);
  for (const auto& name : segment_names) {
    const SegmentStats& base = base_stats.at(name);
    const SegmentStats& own = own_stats.at(name);
    std::vector<double> s_roll, s_pitch;
    for (const RunSummary* s : finished) {
      const SegmentMetrics* m = FindSegment(*s, name);
      if (m == nullptr || !m->visited) continue;
      s_roll.push_back(PercentReductionOfVariance(m->var_roll, base.var_roll.mean));
      s_pitch.push_back(PercentReductionOfVariance(m->var_pitch, base.var_pitch.mean));
    }
    segs[name] = {{"cot_pct", Num(PercentReduction(own.cot.mean, base.cot.mean))},
                  {"s_roll", Num(ComputeMeanStd(s_roll).mean)},
                  {"s_pitch", Num(ComputeMeanStd(s_pitch).mean)}};
  }
  return segs;
}

/// A set's mean CoT, NaN where it is null.
double CotMeanOf(const json& set) {
  return set["cot_mean"].is_null() ? std::nan("") : set["cot_mean"].get<double>();
}

/// Reductions of every mode but the baseline against the baseline; empty without a baseline set.
json Reductions(const std::vector<RunRecord>& runs, const std::vector<std::string>& modes,
                const std::string& baseline, const std::vector<std::string>& segment_names,
                const json& sets, const std::map<std::string, ModeSegmentStats>& stats) {
  json reductions = json::object();
  const bool have_baseline = sets.contains(baseline);
  for (const auto& mode : modes) {
    if (mode == baseline || !have_baseline) continue;
    json red;
    red["cot_pct"] = Num(PercentReduction(CotMeanOf(sets[mode]), CotMeanOf(sets[baseline])));
    red["segments"] =
        SegmentReductions(runs, mode, segment_names, stats.at(baseline), stats.at(mode));
    reductions[mode] = red;
  }
  return reductions;
}

/// One line per run: mode, seed, folder, outcome, CoT, distance and message.
json RunList(const std::vector<RunRecord>& runs) {
  json list = json::array();
  for (const auto& r : runs) {
    json e = {{"mode", r.mode}, {"seed", r.seed}, {"dir", r.dir}};
    if (r.summary) {
      e["outcome"] = OutcomeName(r.summary->outcome);
      e["cot_mean"] = Num(r.summary->cot_mean);
      e["distance_m"] = Num(r.summary->distance_m);
      e["message"] = r.summary->message;
    } else {
      e["outcome"] = "failed";
      e["message"] = r.error;
    }
    list.push_back(e);
  }
  return list;
}

}  // namespace

std::string AggregateExperiment(const std::string& scenario, int runs_per_mode,
                                const std::string& baseline, const std::vector<std::string>& modes,
                                const std::vector<RunRecord>& runs) {
  return AggregateExperiment(scenario, runs_per_mode, baseline, modes, runs, {});
}

std::string AggregateExperiment(const std::string& scenario, int runs_per_mode,
                                const std::string& baseline, const std::vector<std::string>& modes,
                                const std::vector<RunRecord>& runs,
                                const std::vector<SlopeSegment>& course) {
  const std::vector<std::string> segment_names = SegmentNames(runs);
  json j;
  j["scenario"] = scenario;
  j["runs"] = runs_per_mode;
  j["baseline"] = baseline;
  j["modes"] = modes;

  json sets = json::object();
  std::map<std::string, ModeSegmentStats> stats;
  for (const auto& mode : modes) sets[mode] = ModeSet(runs, mode, segment_names, stats[mode]);
  j["sets"] = sets;
  AddSlopeTables(runs, modes, course, &j);
  j["reductions"] = Reductions(runs, modes, baseline, segment_names, sets, stats);
  j["run_list"] = RunList(runs);
  return j.dump(2) + "\n";
}

}  // namespace weaver::experiments
