#include "weaver/experiments/slope_table.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "weaver/experiments/metrics.h"

namespace weaver::experiments {

using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

const SegmentMetrics* MetricsOf(const RunSummary& s, const std::string& name) {
  for (const auto& m : s.segments) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const SegmentPhysics* PhysicsOf(const RunSummary& s, const std::string& name) {
  for (const auto& p : s.physics) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

bool Crossed(const RunSummary& s, const std::string& name) {
  const SegmentMetrics* m = MetricsOf(s, name);
  return m != nullptr && m->crossed;
}

/// Mean and spread over runs of one figure.
json Stats(const std::vector<double>& values) {
  const MeanStd m = ComputeMeanStd(values);
  return {{"mean", Num(m.mean)}, {"std", Num(m.std)}};
}

/// Over the runs' figures: each figure's mean and standard deviation (and the lowest NESM).
json FiguresJson(const std::vector<SlopeFigures>& figures) {
  std::vector<double> cot, copper, nesm_mean, nesm_min, slip_speed, slip_m;
  std::array<std::vector<double>, kJointsPerLeg> mean, rms, peak;
  for (const SlopeFigures& f : figures) {
    cot.push_back(f.cot);
    copper.push_back(f.copper_w);
    nesm_mean.push_back(f.nesm_mean);
    nesm_min.push_back(f.nesm_min);
    slip_speed.push_back(f.slip_speed);
    slip_m.push_back(f.slip_m);
    for (std::size_t j = 0; j < kJointsPerLeg; ++j) {
      mean[j].push_back(f.torque[j].mean);
      rms[j].push_back(f.torque[j].rms);
      peak[j].push_back(f.torque[j].peak);
    }
  }
  json torque = json::object();
  for (std::size_t j = 0; j < kJointsPerLeg; ++j) {
    torque[kJointNames[j]] = {
        {"mean", Stats(mean[j])},
        {"rms", Stats(rms[j])},
        {"peak", Stats(peak[j])},
        {"peak_max",
         Num(peak[j].empty() ? kNaN : *std::max_element(peak[j].begin(), peak[j].end()))}};
  }
  json nesm_lo = Stats(nesm_min);
  nesm_lo["lowest"] =
      Num(nesm_min.empty() ? kNaN : *std::min_element(nesm_min.begin(), nesm_min.end()));
  return {{"runs", static_cast<int>(figures.size())},
          {"cot", Stats(cot)},
          {"torque_by_joint", torque},
          {"copper_w", Stats(copper)},
          {"nesm_mean", Stats(nesm_mean)},
          {"nesm_min", nesm_lo},
          {"slip_speed", Stats(slip_speed)},
          {"slip_m", Stats(slip_m)}};
}

}  // namespace

std::vector<SlopeSegment> SlopeSegmentsOf(const sim::Scenario& scenario) {
  std::vector<SlopeSegment> out;
  for (const sim::SegmentSpec& seg : scenario.segments) {
    SlopeSegment s;
    s.name = seg.name;
    if (seg.type == sim::SegmentType::kSlope) {
      s.profile = sim::kSlopeProfileNames[static_cast<std::size_t>(seg.profile)];
      s.angle_deg = seg.angle_deg;
    } else if (seg.type == sim::SegmentType::kFlat) {
      s.profile = "level";
    }
    out.push_back(s);
  }
  return out;
}

SlopeFigures CombineSegments(const RunSummary& summary, const std::vector<std::string>& names) {
  SlopeFigures f;
  double cot_d = 0.0, cot_dist = 0.0, t_phys = 0.0, copper_t = 0.0, stance_t = 0.0;
  double nesm_t = 0.0, nesm_time = 0.0;
  std::array<double, kJointsPerLeg> mean_t{}, sq_t{};
  f.nesm_min = std::numeric_limits<double>::infinity();
  for (const std::string& name : names) {
    const SegmentMetrics* m = MetricsOf(summary, name);
    const SegmentPhysics* p = PhysicsOf(summary, name);
    if (m == nullptr || !m->crossed || p == nullptr) continue;
    ++f.segments;
    // (23) of the union: sum of mean power x time over m g x total distance, and each segment's
    // mean power x time is its CoT x m g x its distance.
    if (std::isfinite(m->cot_mean)) {
      cot_d += m->cot_mean * m->distance_m;
      cot_dist += m->distance_m;
    }
    f.distance_m += m->distance_m;
    if (std::isfinite(m->nesm_mean)) {
      nesm_t += m->nesm_mean * m->time_s;
      nesm_time += m->time_s;
      f.nesm_min = std::min(f.nesm_min, m->nesm_min);
    }
    t_phys += p->time_s;
    copper_t += p->power_w.copper * p->time_s;
    for (std::size_t j = 0; j < kJointsPerLeg; ++j) {
      mean_t[j] += p->torque_by_joint[j].mean * p->time_s;
      sq_t[j] += p->torque_by_joint[j].rms * p->torque_by_joint[j].rms * p->time_s;
      f.torque[j].peak = std::max(f.torque[j].peak, p->torque_by_joint[j].peak);
    }
    f.slip_m += p->stance_slip_m;
    stance_t += p->stance_time_s;
  }
  if (f.segments == 0) {
    SlopeFigures none;
    none.cot = none.copper_w = none.nesm_mean = none.nesm_min = none.slip_speed = none.slip_m =
        kNaN;
    for (JointTorque& t : none.torque) t = {kNaN, kNaN, kNaN};
    return none;
  }
  f.cot = cot_dist > 0.0 ? cot_d / cot_dist : kNaN;
  f.copper_w = t_phys > 0.0 ? copper_t / t_phys : kNaN;
  for (std::size_t j = 0; j < kJointsPerLeg; ++j) {
    f.torque[j].mean = t_phys > 0.0 ? mean_t[j] / t_phys : kNaN;
    f.torque[j].rms = t_phys > 0.0 ? std::sqrt(sq_t[j] / t_phys) : kNaN;
  }
  f.nesm_mean = nesm_time > 0.0 ? nesm_t / nesm_time : kNaN;
  if (!std::isfinite(f.nesm_min)) f.nesm_min = kNaN;
  f.slip_speed = stance_t > 0.0 ? f.slip_m / stance_t : kNaN;
  return f;
}

double HighestSlopeCrossed(const RunSummary& summary, const std::vector<SlopeSegment>& course) {
  double highest = 0.0;
  for (const SlopeSegment& seg : course) {
    if (seg.is_ramp() && Crossed(summary, seg.name)) highest = std::max(highest, seg.angle_deg);
  }
  return highest;
}

std::vector<std::string> CommonRamps(const std::vector<RunRecord>& runs,
                                     const std::vector<std::string>& sets,
                                     const std::vector<SlopeSegment>& course) {
  std::vector<std::string> common;
  for (const SlopeSegment& seg : course) {
    if (!seg.is_ramp()) continue;
    bool all = true, any = false;
    for (const RunRecord& r : runs) {
      if (!r.summary || std::find(sets.begin(), sets.end(), r.mode) == sets.end()) continue;
      any = true;
      all = all && Crossed(*r.summary, seg.name);
    }
    if (any && all) common.push_back(seg.name);
  }
  return common;
}

namespace {

/// The summaries of the runs of one set that left one.
std::vector<const RunSummary*> SummariesOf(const std::vector<RunRecord>& runs,
                                           const std::string& set) {
  std::vector<const RunSummary*> own;
  for (const RunRecord& r : runs) {
    if (r.mode == set && r.summary) own.push_back(&*r.summary);
  }
  return own;
}

/// The highest ramp [deg] each run crossed: mean, std, min, max and the per-run list.
json HighestSlopeJson(const std::vector<double>& highest) {
  const MeanStd h = ComputeMeanStd(highest);
  return {{"mean", Num(h.mean)},
          {"std", Num(h.std)},
          {"min", Num(highest.empty() ? kNaN : *std::min_element(highest.begin(), highest.end()))},
          {"max", Num(highest.empty() ? kNaN : *std::max_element(highest.begin(), highest.end()))},
          {"per_run", highest}};
}

/// One row of a set's by_segment table: the figures of every run that crossed any of `names`.
json GroupRow(const std::vector<const RunSummary*>& own, const std::string& name,
              const std::string& profile, double angle, const std::vector<std::string>& names) {
  std::vector<SlopeFigures> figures;
  for (const RunSummary* s : own) {
    const SlopeFigures f = CombineSegments(*s, names);
    if (f.segments > 0) figures.push_back(f);
  }
  json row = FiguresJson(figures);
  row["name"] = name;
  row["profile"] = profile;
  row["angle_deg"] = angle;
  return row;
}

/// Per ramp (and the level segments together, the 0 deg point): every run that crossed it.
json BySegment(const std::vector<const RunSummary*>& own, const std::vector<SlopeSegment>& course,
               const std::vector<std::string>& level) {
  json by_segment = json::array();
  if (!level.empty()) by_segment.push_back(GroupRow(own, "level", "level", 0.0, level));
  for (const SlopeSegment& seg : course) {
    if (seg.is_ramp()) {
      by_segment.push_back(GroupRow(own, seg.name, seg.profile, seg.angle_deg, {seg.name}));
    }
  }
  return by_segment;
}

/// One set's slope table: run counts, the highest ramp crossed, the figures over the ramps every
/// run crossed (`common`) and per ramp.
json SetSlopeTable(const std::vector<const RunSummary*>& own,
                   const std::vector<SlopeSegment>& course, const std::vector<std::string>& common,
                   const std::vector<std::string>& level) {
  json t;
  std::vector<double> highest;
  int finished = 0, fell = 0;
  std::vector<SlopeFigures> over_common;
  for (const RunSummary* s : own) {
    highest.push_back(HighestSlopeCrossed(*s, course));
    finished += s->finished() ? 1 : 0;
    fell += s->fell() ? 1 : 0;
    if (!common.empty()) over_common.push_back(CombineSegments(*s, common));
  }
  t["runs"] = static_cast<int>(own.size());
  t["finished"] = finished;
  t["fell"] = fell;
  t["highest_slope_deg"] = HighestSlopeJson(highest);
  t["common"] = common.empty() ? json(nullptr) : FiguresJson(over_common);
  t["by_segment"] = BySegment(own, course, level);
  return t;
}

}  // namespace

void AddSlopeTables(const std::vector<RunRecord>& runs, const std::vector<std::string>& sets,
                    const std::vector<SlopeSegment>& course, json* experiment) {
  if (std::none_of(course.begin(), course.end(),
                   [](const SlopeSegment& s) { return s.is_ramp(); })) {
    return;
  }
  const std::vector<std::string> common = CommonRamps(runs, sets, course);
  std::vector<std::string> level;
  json segments = json::array();
  for (const SlopeSegment& seg : course) {
    if (seg.profile == "level") level.push_back(seg.name);
    segments.push_back(
        {{"name", seg.name}, {"profile", seg.profile}, {"angle_deg", seg.angle_deg}});
  }
  (*experiment)["slopes"] = {{"segments", segments}, {"common_ramps", common}};
  for (const std::string& set : sets) {
    (*experiment)["sets"][set]["slopes"] =
        SetSlopeTable(SummariesOf(runs, set), course, common, level);
  }
}

}  // namespace weaver::experiments
