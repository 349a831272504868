#include "weaver/experiments/metrics.h"

#include <cmath>
#include <limits>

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

double AveragedCot(const std::vector<MetricSample>& samples, double mass) {
  if (samples.size() < 2) return kNaN;
  double power_sum = 0.0;
  for (const auto& s : samples) power_sum += s.power;
  const double mean_power = power_sum / static_cast<double>(samples.size());
  const double dt = samples.back().t - samples.front().t;
  const double dx = samples.back().x - samples.front().x;
  if (dt <= 0.0 || dx <= 1e-6) return kNaN;
  return mean_power / (mass * kGravity * dx / dt);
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
  std::vector<SegmentMetrics> result;
  result.reserve(segments.size());
  for (const auto& seg : segments) {
    SegmentMetrics m;
    m.name = seg.name;
    std::vector<MetricSample> in;
    for (const auto& s : samples) {
      if (s.x >= seg.x_begin && s.x < seg.x_end) in.push_back(s);
    }
    if (in.size() >= 2) {
      m.visited = true;
      m.time_s = in.back().t - in.front().t;
      m.distance_m = in.back().x - in.front().x;
      // Crossed: some sample before the segment and some after it.
      bool before = false, after = false;
      for (const auto& s : samples) {
        before = before || s.x < seg.x_begin + 0.05;
        after = after || s.x >= seg.x_end;
      }
      m.crossed = before && after;
      m.cot_mean = AveragedCot(in, mass);
      std::vector<double> roll, pitch, r_e, h_e, r_p, h_p, c, f, h;
      for (const auto& s : in) {
        roll.push_back(s.roll);
        pitch.push_back(s.pitch);
        r_e.push_back(s.r_e);
        h_e.push_back(s.h_e);
        r_p.push_back(s.r_p);
        h_p.push_back(s.h_p);
        c.push_back(s.c_virt);
        f.push_back(s.f_stride);
        h.push_back(s.h_stride);
      }
      m.var_roll = Variance(roll);
      m.var_pitch = Variance(pitch);
      m.r_e_mean = Mean(r_e);
      m.h_e_mean = Mean(h_e);
      m.r_p_mean = Mean(r_p);
      m.h_p_mean = Mean(h_p);
      m.c_virt_mean = Mean(c);
      m.f_stride_mean = Mean(f);
      m.h_stride_mean = Mean(h);
    } else {
      m.cot_mean = kNaN;
    }
    result.push_back(m);
  }
  return result;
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
