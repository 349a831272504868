#pragma once
/// Configuration of the terrain adaptation (paper sec 4.3.3, 4.3.4, Table 2); YAML section
/// "adaptation".

#include <array>
#include <string>

#include "weaver/common/config.h"

namespace weaver::adaptation {

/// The four adaptation approaches of sec 4.3.4.
enum class AdaptationMode {
  kNonAdaptive = 0,
  kExteroceptive = 1,
  kProprioceptive = 2,
  kCombined = 3
};

/// Names of AdaptationMode as used in YAML and on the command line (index = enumerator).
inline constexpr std::array<const char*, 4> kAdaptationModeNames = {"non-adaptive", "exteroceptive",
                                                                    "proprioceptive", "combined"};

/// Coefficients of the adaptation polynomials (20)-(22). The paper does not publish them; these
/// defaults were fitted in simulation by `scripts/calibrate-adaptation` the paper's way
/// (efficiency and stability: the cheapest set that crosses all 5 terrain draws of a
/// calibration course, trips no servo, stumbles and moves the body no more than the Table 2
/// set; ties within one standard error go to the more conservative set; coordinate descent over
/// the Table 2 ranges, f_stride every 0.1 Hz), on scenarios/calibration/ with the terrain side
/// read by the walking robot, on Coulomb's friction cone. Tuples: config/calibration_tuples.csv;
/// `weaver calibrate` fits them. Four courses gave a tuple (flat 1.1 Hz, slope 0.6, rough_low
/// 1.0, rough_high 0.9); no set crossed every draw of the blocks course, which gave none
/// (docs/results.md).
struct AdaptationCoefficients {
  /// (20) c_virt = b0 + b1 r_ep + b2 r_ep^2 + b3 r_ep^3 [N/m per power of r_ep].
  std::array<double, 4> b = {11321.9317167, -96328.7335457, 276640.828106, -251486.674427};
  /// (21) f_stride = c0 + c1 r_ep + c2 r_ep^2 [Hz per power of r_ep].
  std::array<double, 3> c = {1.19890426205, -3.71205917742, 6.91595545188};
  /// (22) h_stride = d0 + d1 h_e + d2 r_ep + h_p [m].
  std::array<double, 3> d = {0.0664152568782, -0.0972107015596, 0.194395379231};
};

/// Terrain adaptation parameters (sec 4.3.3-4.3.4, Appendix A, Table 2).
struct AdaptationConfig {
  AdaptationMode mode = AdaptationMode::kCombined;  ///< adaptation approach (sec 4.3.4)
  double sigma_r = 0.5;                 ///< roughness error threshold of (19) [-] (Appendix A)
  AdaptationCoefficients coefficients;  ///< (20)-(22), calibrated in simulation
  double c_virt_min = 0.75e3;           ///< Table 2 [N/m]
  double c_virt_max = 70.34e3;          ///< Table 2 [N/m]
  double c_virt_const = 1.06e3;         ///< Table 2, non-adaptive [N/m]
  double f_stride_min = 0.6;            ///< Table 2 [Hz]
  double f_stride_max = 1.1;            ///< Table 2 [Hz]
  double f_stride_const = 0.6;          ///< Table 2, non-adaptive [Hz]
  double h_stride_min = 2.31e-2;        ///< Table 2 [m]
  double h_stride_max = 13.18e-2;       ///< Table 2 [m]
  double h_stride_const = 9.89e-2;      ///< Table 2, non-adaptive [m]

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    v.Enum("mode", mode, kAdaptationModeNames, "adaptation approach (sec 4.3.4)");
    v.Field("sigma_r", sigma_r,
            {"-", {0.0, 10.0}, "roughness error threshold |r_e - r_p| of (19)"});
    v.Field("b", coefficients.b,
            {"N/m",
             {-1e9, 1e9},
             "(20) c_virt = b0 + b1 r + b2 r^2 + b3 r^3 (fitted: scripts/calibrate-adaptation)"});
    v.Field("c", coefficients.c,
            {"Hz",
             {-1e3, 1e3},
             "(21) f_stride = c0 + c1 r + c2 r^2 (fitted: scripts/calibrate-adaptation)"});
    v.Field("d", coefficients.d,
            {"m",
             {-1e3, 1e3},
             "(22) h_stride = d0 + d1 h_e + d2 r + h_p (fitted: scripts/calibrate-adaptation)"});
    v.Field("c_virt_min", c_virt_min,
            {"N/m", {1.0, 1e7}, "virtual stiffness lower bound (Table 2)"});
    v.Field("c_virt_max", c_virt_max,
            {"N/m", {1.0, 1e7}, "virtual stiffness upper bound (Table 2)"});
    v.Field("c_virt_const", c_virt_const,
            {"N/m", {1.0, 1e7}, "non-adaptive virtual stiffness (Table 2)"});
    v.Field("f_stride_min", f_stride_min,
            {"Hz", {0.01, 10.0}, "stride frequency lower bound (Table 2)"});
    v.Field("f_stride_max", f_stride_max,
            {"Hz", {0.01, 10.0}, "stride frequency upper bound (Table 2)"});
    v.Field("f_stride_const", f_stride_const,
            {"Hz", {0.01, 10.0}, "non-adaptive stride frequency (Table 2)"});
    v.Field("h_stride_min", h_stride_min, {"m", {0.0, 1.0}, "stride height lower bound (Table 2)"});
    v.Field("h_stride_max", h_stride_max, {"m", {0.0, 1.0}, "stride height upper bound (Table 2)"});
    v.Field("h_stride_const", h_stride_const,
            {"m", {0.0, 1.0}, "non-adaptive stride height (Table 2)"});
  }

  /// Each range must be ordered and contain its non-adaptive constant.
  void Check(ConfigProblems& problems) const {
    CheckRange(problems, "c_virt", c_virt_min, c_virt_const, c_virt_max);
    CheckRange(problems, "f_stride", f_stride_min, f_stride_const, f_stride_max);
    CheckRange(problems, "h_stride", h_stride_min, h_stride_const, h_stride_max);
  }

 private:
  static void CheckRange(ConfigProblems& problems, const char* name, double min, double constant,
                         double max) {
    const std::string base(name);
    if (min >= max) problems.Add(base + "_min", "must be below " + base + "_max");
    if (constant < min || constant > max) {
      problems.Add(base + "_const", "must lie in [" + base + "_min, " + base + "_max]");
    }
  }
};

}  // namespace weaver::adaptation
