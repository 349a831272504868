#include "weaver/experiments/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "weaver/common/types.h"

namespace weaver::experiments {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
}  // namespace

MetricAccumulator::MetricAccumulator(std::vector<SegmentSpan> segments, double mass)
    : segments_(std::move(segments)), mass_(mass), per_segment_(segments_.size()) {}

void MetricAccumulator::Running::Add(const MetricSample& s) {
  if (n == 0) first = s;
  last = s;
  ++n;
  const double k = static_cast<double>(n);
  power += s.power;
  // Welford's update of the mean and the sum of squared deviations.
  const double d_roll = s.roll - roll_mean;
  roll_mean += d_roll / k;
  roll_m2 += d_roll * (s.roll - roll_mean);
  const double d_pitch = s.pitch - pitch_mean;
  pitch_mean += d_pitch / k;
  pitch_m2 += d_pitch * (s.pitch - pitch_mean);
  r_e += s.r_e;
  h_e += s.h_e;
  r_p += s.r_p;
  h_p += s.h_p;
  c_virt += s.c_virt;
  f_stride += s.f_stride;
  h_stride += s.h_stride;
  nesm += s.nesm;
  nesm_min = n == 1 ? s.nesm : std::min(nesm_min, s.nesm);
}

double MetricAccumulator::Running::Cot(double mass) const {
  if (n < 2) return kNaN;
  const double mean_power = power / static_cast<double>(n);
  const double dt = last.t - first.t;
  const double dx = last.x - first.x;
  if (dt <= 0.0 || dx <= 1e-6) return kNaN;
  return mean_power / (mass * kGravity * dx / dt);
}

void MetricAccumulator::Add(const MetricSample& s) {
  x_min_ = all_.n == 0 ? s.x : std::min(x_min_, s.x);
  x_max_ = all_.n == 0 ? s.x : std::max(x_max_, s.x);
  all_.Add(s);
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    if (s.x >= segments_[i].x_begin && s.x < segments_[i].x_end) per_segment_[i].Add(s);
  }
}

double MetricAccumulator::cot_mean() const { return all_.Cot(mass_); }

std::vector<SegmentMetrics> MetricAccumulator::segment_metrics() const {
  std::vector<SegmentMetrics> result;
  result.reserve(segments_.size());
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const SegmentSpan& seg = segments_[i];
    const Running& r = per_segment_[i];
    SegmentMetrics m;
    m.name = seg.name;
    m.cot_mean = kNaN;
    if (r.n >= 2) {
      const double n = static_cast<double>(r.n);
      m.visited = true;
      m.time_s = r.last.t - r.first.t;
      m.distance_m = r.last.x - r.first.x;
      // Crossed: some sample before the segment and some after it.
      m.crossed = x_min_ < seg.x_begin + 0.05 && x_max_ >= seg.x_end;
      m.cot_mean = r.Cot(mass_);
      m.var_roll = r.roll_m2 / n;
      m.var_pitch = r.pitch_m2 / n;
      m.r_e_mean = r.r_e / n;
      m.h_e_mean = r.h_e / n;
      m.r_p_mean = r.r_p / n;
      m.h_p_mean = r.h_p / n;
      m.c_virt_mean = r.c_virt / n;
      m.f_stride_mean = r.f_stride / n;
      m.h_stride_mean = r.h_stride / n;
      m.nesm_mean = r.nesm / n;
      m.nesm_min = r.nesm_min;
    }
    result.push_back(m);
  }
  return result;
}

double AveragedCot(const std::vector<MetricSample>& samples, double mass) {
  MetricAccumulator acc({}, mass);
  for (const auto& s : samples) acc.Add(s);
  return acc.cot_mean();
}

double Variance(const std::vector<double>& values) {
  if (values.size() < 2) return 0.0;
  const double m = Mean(values);
  double s = 0.0;
  for (double x : values) s += (x - m) * (x - m);
  return s / static_cast<double>(values.size());
}

std::vector<SegmentMetrics> ComputeSegmentMetrics(const std::vector<MetricSample>& samples,
                                                  const std::vector<SegmentSpan>& segments,
                                                  double mass) {
  MetricAccumulator acc(segments, mass);
  for (const auto& s : samples) acc.Add(s);
  return acc.segment_metrics();
}

double PercentReductionOfVariance(double var_adaptive, double var_baseline) {
  if (!(var_baseline > 0.0)) return kNaN;
  return 100.0 * (1.0 - var_adaptive / var_baseline);
}

double PercentReduction(double value, double baseline) {
  if (!(baseline > 0.0) || !std::isfinite(value)) return kNaN;
  return 100.0 * (1.0 - value / baseline);
}

MeanStd ComputeMeanStd(const std::vector<double>& values) {
  MeanStd r;
  double sum = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) {
      sum += v;
      ++r.count;
    }
  }
  if (r.count == 0) {
    r.mean = kNaN;
    r.std = kNaN;
    return r;
  }
  r.mean = sum / r.count;
  double ss = 0.0;
  for (double v : values) {
    if (std::isfinite(v)) ss += (v - r.mean) * (v - r.mean);
  }
  r.std = r.count > 1 ? std::sqrt(ss / (r.count - 1)) : 0.0;
  return r;
}

}  // namespace weaver::experiments
