#include "weaver/experiments/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "weaver/common/types.h"

namespace weaver::experiments {
namespace {

// Synthetic run: constant speed v along x, constant power, roll a sine of known variance.
std::vector<MetricSample> SyntheticRun(double v, double power, double roll_amp, double t_end) {
  std::vector<MetricSample> samples;
  for (double t = 0.0; t <= t_end + 1e-9; t += 0.05) {
    MetricSample s;
    s.t = t;
    s.x = v * t;
    s.power = power;
    s.roll = roll_amp * std::sin(2 * kPi * t);
    s.pitch = 0.01;
    s.c_virt = 1000.0 + 100.0 * t;
    samples.push_back(s);
  }
  return samples;
}

TEST(MetricsTest, AveragedCotMatchesEquation23) {
  const auto run = SyntheticRun(0.2, 150.0, 0.0, 10.0);
  // (23): 150 W / (10.3 kg * 9.81 * 0.2 m/s).
  EXPECT_NEAR(AveragedCot(run, 10.3), 150.0 / (10.3 * kGravity * 0.2), 1e-9);
}

TEST(MetricsTest, CotIsNaNWithoutProgress) {
  auto run = SyntheticRun(0.0, 150.0, 0.0, 5.0);
  EXPECT_TRUE(std::isnan(AveragedCot(run, 10.3)));
}

TEST(MetricsTest, SegmentsSplitByPositionWithVarianceOfSine) {
  // 0.2 m/s for 20 s covers x in [0, 4]: two segments of 2 m.
  const auto run = SyntheticRun(0.2, 100.0, 0.1, 20.0);
  const auto segs =
      ComputeSegmentMetrics(run, {{"A", 0.0, 2.0}, {"B", 2.0, 4.0}, {"C", 4.0, 6.0}}, 10.0);
  ASSERT_EQ(segs.size(), 3u);
  EXPECT_TRUE(segs[0].visited);
  EXPECT_TRUE(segs[0].crossed);
  EXPECT_NEAR(segs[0].cot_mean, 100.0 / (10.0 * kGravity * 0.2), 1e-6);
  // Variance of a*sin over whole periods = a^2/2 (10 s = 10 periods, sampled finely).
  EXPECT_NEAR(segs[0].var_roll, 0.1 * 0.1 / 2, 2e-4);
  EXPECT_NEAR(segs[0].var_pitch, 0.0, 1e-15);
  EXPECT_NEAR(segs[0].c_virt_mean, 1000.0 + 100.0 * 5.0, 5.0);
  EXPECT_FALSE(segs[2].visited);
  EXPECT_TRUE(std::isnan(segs[2].cot_mean));
}

// NESM per segment: the mean and the lowest of the segment's own samples, NaN where unvisited.
TEST(MetricsTest, NesmMeanAndMinimumPerSegment) {
  auto run = SyntheticRun(0.2, 100.0, 0.0, 20.0);
  for (MetricSample& s : run) s.nesm = s.x < 2.0 ? 0.05 + 0.01 * std::sin(2 * kPi * s.t) : 0.02;
  run[40].nesm = -0.01;  // t = 2 s, x = 0.4 m: one sample with the CoM outside the support
  const auto segs =
      ComputeSegmentMetrics(run, {{"A", 0.0, 2.0}, {"B", 2.0, 4.0}, {"C", 4.0, 6.0}}, 10.0);
  EXPECT_DOUBLE_EQ(segs[0].nesm_min, -0.01);
  EXPECT_NEAR(segs[0].nesm_mean, 0.05 - 0.06 / 200.0, 1e-3);
  EXPECT_DOUBLE_EQ(segs[1].nesm_min, 0.02);
  EXPECT_NEAR(segs[1].nesm_mean, 0.02, 1e-12);
  EXPECT_TRUE(std::isnan(segs[2].nesm_mean));
  EXPECT_TRUE(std::isnan(segs[2].nesm_min));
}

// The running sums agree with a direct two-pass computation over each segment's samples, on
// a walk that wanders back and forth across segment borders (a soak's laps).
TEST(MetricsTest, RunningMetricsEqualTwoPassOnes) {
  std::vector<MetricSample> samples;
  std::uint32_t state = 7;
  auto uniform = [&state] {
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / 16777216.0;
  };
  for (int k = 0; k < 3000; ++k) {
    MetricSample s;
    s.t = 0.05 * k;
    s.x = 1.5 + 1.4 * std::sin(0.002 * k) + 0.01 * uniform();
    s.power = 100.0 + 50.0 * uniform();
    s.roll = 0.05 * (uniform() - 0.5) + 0.3;  // offset: the variance's cancellation test
    s.pitch = 0.02 * uniform();
    s.r_e = uniform();
    s.h_stride = 0.05 + 0.01 * uniform();
    samples.push_back(s);
  }
  const std::vector<SegmentSpan> spans = {{"A", 0.0, 1.0}, {"B", 1.0, 2.0}, {"C", 2.0, 5.0}};
  const std::vector<SegmentMetrics> got = ComputeSegmentMetrics(samples, spans, 10.3);
  ASSERT_EQ(got.size(), spans.size());
  constexpr double kTol = 1e-12;  // rounding of running vs two-pass sums
  for (std::size_t i = 0; i < spans.size(); ++i) {
    std::vector<MetricSample> in;
    std::vector<double> roll, pitch;
    double r_e = 0.0, h_stride = 0.0;
    for (const auto& s : samples) {
      if (s.x < spans[i].x_begin || s.x >= spans[i].x_end) continue;
      in.push_back(s);
      roll.push_back(s.roll);
      pitch.push_back(s.pitch);
      r_e += s.r_e;
      h_stride += s.h_stride;
    }
    ASSERT_GE(in.size(), 2u) << spans[i].name;
    const double n = static_cast<double>(in.size());
    EXPECT_NEAR(got[i].var_roll, Variance(roll), kTol) << spans[i].name;
    EXPECT_NEAR(got[i].var_pitch, Variance(pitch), kTol) << spans[i].name;
    EXPECT_NEAR(got[i].r_e_mean, r_e / n, kTol) << spans[i].name;
    EXPECT_NEAR(got[i].h_stride_mean, h_stride / n, kTol) << spans[i].name;
    EXPECT_NEAR(got[i].time_s, in.back().t - in.front().t, kTol);
    EXPECT_NEAR(got[i].distance_m, in.back().x - in.front().x, kTol);
    double power = 0.0;
    for (const auto& s : in) power += s.power;
    const double dx = in.back().x - in.front().x;
    const double dt = in.back().t - in.front().t;
    if (dx <= 1e-6) {
      EXPECT_TRUE(std::isnan(got[i].cot_mean)) << spans[i].name;  // no progress: no CoT
    } else {
      const double cot = (power / n) / (10.3 * kGravity * dx / dt);
      EXPECT_NEAR(got[i].cot_mean, cot, 1e-9 * std::abs(cot)) << spans[i].name;
    }
  }
  EXPECT_TRUE(got[1].crossed);   // walked from below 1.05 m to beyond 2 m
  EXPECT_FALSE(got[2].crossed);  // never reached 5 m
}

TEST(MetricsTest, ReductionOfVarianceEquation24) {
  EXPECT_DOUBLE_EQ(PercentReductionOfVariance(0.5, 2.0), 75.0);
  EXPECT_DOUBLE_EQ(PercentReductionOfVariance(4.0, 2.0), -100.0);
  EXPECT_TRUE(std::isnan(PercentReductionOfVariance(1.0, 0.0)));
  EXPECT_NEAR(PercentReduction(36.43, 51.74), 29.59, 0.01);  // the paper's figure
  EXPECT_NEAR(PercentReduction(43.00, 51.74), 16.89, 0.01);
}

TEST(MetricsTest, MeanStdIgnoresNonFinite) {
  const MeanStd m = ComputeMeanStd({1.0, 2.0, 3.0, std::nan("")});
  EXPECT_EQ(m.count, 3);
  EXPECT_DOUBLE_EQ(m.mean, 2.0);
  EXPECT_DOUBLE_EQ(m.std, 1.0);
}

}  // namespace
}  // namespace weaver::experiments
