#pragma once
/// Performance criteria of the paper's experiments (sec 5.4): averaged cost of transport (23)
/// per segment, variance of roll and pitch, and the percentage reduction of variance (24).

#include <limits>
#include <string>
#include <vector>

namespace weaver::experiments {

/// One sample of a run, at the logging rate.
struct MetricSample {
  double t = 0.0;      ///< [s]
  double x = 0.0;      ///< ground-truth body x in W [m] (along the course)
  double y = 0.0;      ///< [m]
  double power = 0.0;  ///< U*I at the battery [W]
  double roll = 0.0;   ///< body roll [rad]
  double pitch = 0.0;  ///< body pitch [rad]
  double r_e = 0.0, h_e = 0.0, r_p = 0.0, h_p = 0.0;  ///< perception outputs
  double c_virt = 0.0;                                ///< [N/m]
  double f_stride = 0.0;                              ///< [Hz]
  double h_stride = 0.0;                              ///< [m]
  double nesm = 0.0;  ///< NESM of the support feet (stack ControllerData::nesm) [m]
};

/// Segment of the course by ground-truth x.
struct SegmentSpan {
  std::string name;      ///< segment name (scenario file)
  double x_begin = 0.0;  ///< start of the segment along x_W [m]
  double x_end = 0.0;    ///< end of the segment along x_W [m]
};

/// Per-segment results of one run (DESIGN.md summary.json `segments`).
struct SegmentMetrics {
  std::string name;         ///< segment name (scenario file)
  bool visited = false;     ///< the robot spent time in the segment
  bool crossed = false;     ///< it entered at x_begin and left at x_end
  double time_s = 0.0;      ///< time spent in the segment [s]
  double distance_m = 0.0;  ///< net progress along x inside the segment [m]
  double cot_mean = 0.0;    ///< (23): mean(U I) / (m g dx/dt); NaN if no progress
  double var_roll = 0.0;    ///< variance of roll [rad^2]
  double var_pitch = 0.0;   ///< variance of pitch [rad^2]
  /// NESM (Hirose et al. 2001) of the commanded stance feet at the logged samples: mean and
  /// lowest [m]; NaN where the segment was not visited. Sampled at the log rate, so the lowest
  /// value can miss a dip shorter than a log period.
  double nesm_mean = std::numeric_limits<double>::quiet_NaN();
  double nesm_min = std::numeric_limits<double>::quiet_NaN();
  /// mean perception outputs over the segment
  double r_e_mean = 0.0, h_e_mean = 0.0, r_p_mean = 0.0, h_p_mean = 0.0;
  /// mean adaptation outputs [N/m, Hz, m]
  double c_virt_mean = 0.0, f_stride_mean = 0.0, h_stride_mean = 0.0;
};

/// (23)-(24) from samples added one at a time, in memory that does not grow with the run (a
/// soak walks for hours): AveragedCot and ComputeSegmentMetrics of the same samples, to
/// rounding (running means and Welford variances instead of two passes).
class MetricAccumulator {
 public:
  /// Metrics per segment of `segments` (none: the whole run only) for a robot of `mass` [kg].
  explicit MetricAccumulator(std::vector<SegmentSpan> segments = {}, double mass = 1.0);
  /// One sample, in time order.
  void Add(const MetricSample& s);
  /// Samples so far.
  std::size_t count() const { return all_.n; }
  /// The first and the last sample (zeros before the first).
  const MetricSample& first() const { return all_.first; }
  const MetricSample& last() const { return all_.last; }
  /// AveragedCot of all samples (NaN as there).
  double cot_mean() const;
  /// ComputeSegmentMetrics of all samples.
  std::vector<SegmentMetrics> segment_metrics() const;

 private:
  // Running sums of one segment (or of the whole run).
  struct Running {
    std::size_t n = 0;
    MetricSample first, last;
    double power = 0.0;
    double roll_mean = 0.0, roll_m2 = 0.0, pitch_mean = 0.0, pitch_m2 = 0.0;
    double r_e = 0.0, h_e = 0.0, r_p = 0.0, h_p = 0.0, c_virt = 0.0, f_stride = 0.0, h_stride = 0.0;
    double nesm = 0.0, nesm_min = 0.0;
    void Add(const MetricSample& s);
    double Cot(double mass) const;
  };
  std::vector<SegmentSpan> segments_;
  double mass_;
  Running all_;
  std::vector<Running> per_segment_;
  double x_min_ = 0.0;  ///< lowest x of any sample (for "crossed")
  double x_max_ = 0.0;  ///< highest x of any sample
};

/// Averaged cost of transport (23) over samples: (1/n sum P_i) / (m g dx/dt). Returns NaN when
/// the robot made no forward progress.
double AveragedCot(const std::vector<MetricSample>& samples, double mass);

/// Splits a run's samples into segments by x and computes each segment's metrics.
std::vector<SegmentMetrics> ComputeSegmentMetrics(const std::vector<MetricSample>& samples,
                                                  const std::vector<SegmentSpan>& segments,
                                                  double mass);

/// Population variance (1/n) of values; 0 for fewer than two values.
double Variance(const std::vector<double>& values);

/// (24): S = 100 (1 - Var_adaptive / Var_non-adaptive) [%].
double PercentReductionOfVariance(double var_adaptive, double var_baseline);

/// CoT reduction against a baseline [%]: 100 (1 - CoT / CoT_baseline).
double PercentReduction(double value, double baseline);

/// Mean and sample standard deviation of the finite values; count of finite values.
struct MeanStd {
  double mean = 0.0;  ///< NaN for no values
  double std = 0.0;   ///< sample standard deviation, NaN for < 2 values
  int count = 0;      ///< number of values
};
/// Mean and sample standard deviation of `values`.
MeanStd ComputeMeanStd(const std::vector<double>& values);

}  // namespace weaver::experiments
