#pragma once
/// Configuration of the terrain adaptation (paper sec 4.3.3, 4.3.4, Table 2); YAML section
/// "adaptation".

#include <array>
#include <string>

#include "weaver/common/config.h"

namespace weaver {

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

/// Polynomial coefficients of (20)-(22).
///
/// PROVISIONAL defaults: the paper does not publish b, c, d. These follow its qualitative result
/// (flat terrain r_ep = 0: stiff 70.34e3 N/m, fast 1.1 Hz, low 0.0231 m strides; rough terrain
/// r_ep >= 0.5: soft ~1e3 N/m, 0.6 Hz, high ~0.12 m strides) and are to be replaced by a fit in
/// simulation (`weaver calibrate`, FitAdaptationCoefficients).
///  - c_virt(r) = 1000 + 69340 (1 - 2 r)^3: monotone decreasing, 70340 at r = 0, 1000 at 0.5.
///  - f_stride(r) = 1.1 - 1.25 r + 0.5 r^2: monotone decreasing on [0, 1.25], 0.6 at r = 0.5.
///  - h_stride = 0.0231 + 0.05 h_e + 0.19 r_ep (+ h_p): 0.1181 m at r_ep = 0.5, h_e = 0.
struct AdaptationCoefficients {
  /// (20) c_virt = b0 + b1 r_ep + b2 r_ep^2 + b3 r_ep^3 [N/m per power of r_ep].
  std::array<double, 4> b = {70340.0, -416040.0, 832080.0, -554720.0};
  /// (21) f_stride = c0 + c1 r_ep + c2 r_ep^2 [Hz per power of r_ep].
  std::array<double, 3> c = {1.1, -1.25, 0.5};
  /// (22) h_stride = d0 + d1 h_e + d2 r_ep + h_p [m].
  std::array<double, 3> d = {0.0231, 0.05, 0.19};
};

/// Terrain adaptation parameters (sec 4.3.3-4.3.4, Appendix A, Table 2).
struct AdaptationConfig {
  AdaptationMode mode = AdaptationMode::kCombined;  ///< adaptation approach (sec 4.3.4)
  double sigma_r = 0.5;                 ///< roughness error threshold of (19) [-] (Appendix A)
  AdaptationCoefficients coefficients;  ///< (20)-(22), provisional until calibrated
  double c_virt_min = 0.75e3;           ///< Table 2 [N/m]
  double c_virt_max = 70.34e3;          ///< Table 2 [N/m]
  double c_virt_const = 1.06e3;         ///< Table 2, non-adaptive [N/m]
  double f_stride_min = 0.6;            ///< Table 2 [Hz]
  double f_stride_max = 1.1;            ///< Table 2 [Hz]
  double f_stride_const = 0.6;          ///< Table 2, non-adaptive [Hz]
  double h_stride_min = 2.31e-2;        ///< Table 2 [m]
  double h_stride_max = 13.18e-2;       ///< Table 2 [m]
  double h_stride_const = 9.89e-2;      ///< Table 2, non-adaptive [m]

  template <class V>
  void VisitFields(V& v) {
    v.Enum("mode", mode, kAdaptationModeNames, "adaptation approach (sec 4.3.4)");
    v.Field("sigma_r", sigma_r,
            {"-", {0.0, 10.0}, "roughness error threshold |r_e - r_p| of (19)"});
    v.Field("b", coefficients.b,
            {"N/m",
             {-1e9, 1e9},
             "(20) c_virt = b0 + b1 r + b2 r^2 + b3 r^3 (defaults provisional: fit with weaver "
             "calibrate)"});
    v.Field(
        "c", coefficients.c,
        {"Hz",
         {-1e3, 1e3},
         "(21) f_stride = c0 + c1 r + c2 r^2 (defaults provisional: fit with weaver calibrate)"});
    v.Field("d", coefficients.d,
            {"m",
             {-1e3, 1e3},
             "(22) h_stride = d0 + d1 h_e + d2 r + h_p (defaults provisional: fit with weaver "
             "calibrate)"});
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

}  // namespace weaver
