#include "weaver/adaptation/adaptation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "weaver/adaptation/calibration.h"

namespace weaver::adaptation {
namespace {

// Polynomials of a few terms evaluated in double: agreement to rounding.
constexpr double kTol = 1e-9;

/// Hand-checkable coefficients: c_virt = 1000 + 2000 r + 3000 r^2 + 4000 r^3,
/// f_stride = 0.7 + 0.2 r + 0.1 r^2, h_stride = 0.03 + 0.02 h_e + 0.04 r + h_p.
AdaptationConfig HandConfig(AdaptationMode mode) {
  AdaptationConfig config;
  config.mode = mode;
  config.coefficients.b = {1000.0, 2000.0, 3000.0, 4000.0};
  config.coefficients.c = {0.7, 0.2, 0.1};
  config.coefficients.d = {0.03, 0.02, 0.04};
  return config;
}

TEST(AdaptTest, CombinedEvaluatesPolynomialsByHand) {
  const AdaptationConfig config = HandConfig(AdaptationMode::kCombined);
  // r_e = 0.5 and r_p = 0.3 agree within sigma_r = 0.5, so r_ep = r_e = 0.5:
  // c_virt = 1000 + 1000 + 750 + 500 = 3250, f = 0.7 + 0.1 + 0.025 = 0.825,
  // h = 0.03 + 0.02 * 0.25 + 0.04 * 0.5 + 0.01 = 0.065.
  const AdaptationOutput out = Adapt(config, {0.5, 0.25, 0.3, 0.01});
  EXPECT_EQ(out.source, RoughnessSource::kExteroceptive);
  EXPECT_NEAR(out.r_ep, 0.5, kTol);
  EXPECT_NEAR(out.c_virt, 3250.0, kTol);
  EXPECT_NEAR(out.f_stride, 0.825, kTol);
  EXPECT_NEAR(out.h_stride, 0.065, kTol);
  EXPECT_FALSE(out.c_virt_clamped || out.f_stride_clamped || out.h_stride_clamped);
  EXPECT_TRUE(out.input_valid);
}

TEST(AdaptTest, CombinedSwitchesToProprioceptiveWhenEstimatesDisagree) {
  const AdaptationConfig config = HandConfig(AdaptationMode::kCombined);
  // High grass: the cameras see rough terrain (r_e = 0.9), the feet feel even ground (0.1).
  const AdaptationOutput out = Adapt(config, {0.9, 0.0, 0.1, 0.0});
  EXPECT_EQ(out.source, RoughnessSource::kProprioceptive);
  EXPECT_NEAR(out.r_ep, 0.1, kTol);
  EXPECT_NEAR(out.c_virt, 1000.0 + 200.0 + 30.0 + 4.0, kTol);
}

TEST(AdaptTest, SwitchesExactlyAtSigmaR) {
  RoughnessSource source = RoughnessSource::kNone;
  // Values exactly representable, so |r_e - r_p| == sigma_r holds in floating point.
  EXPECT_EQ(CombineRoughness(0.75, 0.25, 0.5, &source), 0.25);
  EXPECT_EQ(source, RoughnessSource::kProprioceptive);
  EXPECT_EQ(CombineRoughness(0.25, 0.75, 0.5, &source), 0.75);
  EXPECT_EQ(source, RoughnessSource::kProprioceptive);
  const double just_below = std::nextafter(0.75, 0.0);
  EXPECT_EQ(CombineRoughness(just_below, 0.25, 0.5, &source), just_below);
  EXPECT_EQ(source, RoughnessSource::kExteroceptive);
}

TEST(AdaptTest, NonAdaptiveReturnsTable2Constants) {
  const AdaptationConfig config = HandConfig(AdaptationMode::kNonAdaptive);
  const AdaptationOutput out = Adapt(config, {0.9, 0.5, 0.1, 0.05});
  EXPECT_EQ(out.source, RoughnessSource::kNone);
  EXPECT_EQ(out.c_virt, 1.06e3);
  EXPECT_EQ(out.f_stride, 0.6);
  EXPECT_EQ(out.h_stride, 9.89e-2);
}

TEST(AdaptTest, ExteroceptiveIgnoresProprioceptiveSignals) {
  const AdaptationConfig config = HandConfig(AdaptationMode::kExteroceptive);
  // r_p and h_p are far off (and r_e - r_p exceeds sigma_r): they must not matter.
  const AdaptationOutput out = Adapt(config, {0.5, 0.25, 1.2, 0.04});
  EXPECT_EQ(out.source, RoughnessSource::kExteroceptive);
  EXPECT_NEAR(out.r_ep, 0.5, kTol);
  EXPECT_NEAR(out.h_stride, 0.03 + 0.005 + 0.02, kTol);
  const AdaptationOutput nan_p =
      Adapt(config, {0.5, 0.25, std::numeric_limits<double>::quiet_NaN(), 0.0});
  EXPECT_TRUE(nan_p.input_valid);
  EXPECT_NEAR(nan_p.c_virt, 3250.0, kTol);
}

TEST(AdaptTest, ProprioceptiveIgnoresExteroceptiveSignals) {
  const AdaptationConfig config = HandConfig(AdaptationMode::kProprioceptive);
  const AdaptationOutput out = Adapt(config, {0.0, 0.9, 0.5, 0.01});
  EXPECT_EQ(out.source, RoughnessSource::kProprioceptive);
  EXPECT_NEAR(out.r_ep, 0.5, kTol);
  // h_e is zeroed: 0.03 + 0.04 * 0.5 + 0.01.
  EXPECT_NEAR(out.h_stride, 0.06, kTol);
}

TEST(AdaptTest, ClampsToTable2Ranges) {
  AdaptationConfig config = HandConfig(AdaptationMode::kCombined);
  config.coefficients.b = {1e6, 0.0, 0.0, 0.0};
  config.coefficients.c = {0.1, 0.0, 0.0};
  config.coefficients.d = {0.5, 0.0, 0.0};
  const AdaptationOutput high = Adapt(config, {0.0, 0.0, 0.0, 0.0});
  EXPECT_EQ(high.c_virt, config.c_virt_max);
  EXPECT_EQ(high.f_stride, config.f_stride_min);
  EXPECT_EQ(high.h_stride, config.h_stride_max);
  EXPECT_TRUE(high.c_virt_clamped && high.f_stride_clamped && high.h_stride_clamped);

  config.coefficients.b = {0.0, 0.0, 0.0, 0.0};
  config.coefficients.c = {5.0, 0.0, 0.0};
  config.coefficients.d = {-1.0, 0.0, 0.0};
  const AdaptationOutput low = Adapt(config, {0.0, 0.0, 0.0, 0.0});
  EXPECT_EQ(low.c_virt, config.c_virt_min);
  EXPECT_EQ(low.f_stride, config.f_stride_max);
  EXPECT_EQ(low.h_stride, config.h_stride_min);
}

TEST(AdaptTest, DefaultsAreTheFitOfTheCommittedCalibrationTuples) {
  // The shipped coefficients are what `weaver calibrate` makes of config/calibration_tuples.csv
  // (written by scripts/calibrate-adaptation): no hand edits between the two.
  const std::vector<CalibrationTuple> tuples =
      ReadCalibrationCsv(std::string(WEAVER_SOURCE_DIR) + "/config/calibration_tuples.csv");
  ASSERT_GE(tuples.size(), kMinCalibrationTuples);
  const AdaptationCoefficients fit = FitAdaptationCoefficients(tuples);
  const AdaptationCoefficients shipped = AdaptationConfig{}.coefficients;
  for (std::size_t i = 0; i < fit.b.size(); ++i) {
    EXPECT_NEAR(shipped.b[i], fit.b[i], 1e-6 * std::max(1.0, std::abs(fit.b[i]))) << i;
  }
  for (std::size_t i = 0; i < fit.c.size(); ++i) EXPECT_NEAR(shipped.c[i], fit.c[i], 1e-9) << i;
  for (std::size_t i = 0; i < fit.d.size(); ++i) EXPECT_NEAR(shipped.d[i], fit.d[i], 1e-9) << i;
  // And the adapted parameters stay inside the Table 2 ranges over the whole roughness range of
  // the perception (r_p,max = 1.25), extrapolation included.
  AdaptationConfig config;
  config.mode = AdaptationMode::kExteroceptive;
  for (double r = 0.0; r <= 1.25; r += 0.05) {
    const AdaptationOutput out = Adapt(config, {r, 0.0, 0.0, 0.0});
    EXPECT_GE(out.c_virt, config.c_virt_min) << r;
    EXPECT_LE(out.c_virt, config.c_virt_max) << r;
    EXPECT_GE(out.f_stride, config.f_stride_min) << r;
    EXPECT_LE(out.f_stride, config.f_stride_max) << r;
    EXPECT_GE(out.h_stride, config.h_stride_min) << r;
    EXPECT_LE(out.h_stride, config.h_stride_max) << r;
  }
}

TEST(AdaptTest, NonFiniteInputFallsBackToConstants) {
  const AdaptationConfig config = HandConfig(AdaptationMode::kCombined);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const AdaptationOutput out = Adapt(config, {0.2, nan, 0.2, 0.0});
  EXPECT_FALSE(out.input_valid);
  EXPECT_EQ(out.c_virt, config.c_virt_const);
  EXPECT_EQ(out.f_stride, config.f_stride_const);
  EXPECT_EQ(out.h_stride, config.h_stride_const);
}

TEST(AdaptationModeTest, NamesRoundTrip) {
  for (AdaptationMode mode : {AdaptationMode::kNonAdaptive, AdaptationMode::kExteroceptive,
                              AdaptationMode::kProprioceptive, AdaptationMode::kCombined}) {
    const auto parsed = ParseMode(ModeName(mode));
    ASSERT_TRUE(parsed.has_value()) << ModeName(mode);
    EXPECT_EQ(*parsed, mode);
  }
  EXPECT_EQ(std::string(ModeName(AdaptationMode::kNonAdaptive)), "non-adaptive");
  EXPECT_FALSE(ParseMode("Combined").has_value());
  EXPECT_FALSE(ParseMode("").has_value());
  EXPECT_EQ(std::string(RoughnessSourceName(RoughnessSource::kProprioceptive)), "proprioceptive");
}

struct Root {
  AdaptationConfig adaptation;
  template <class V>
  void VisitFields(V& v) {
    v.Section("adaptation", adaptation, "terrain adaptation");
  }
};

TEST(AdaptationConfigTest, DefaultsPrintAndLoadBack) {
  const Root defaults;
  const Root loaded = LoadConfigText<Root>(ConfigToYaml(defaults), "defaults");
  EXPECT_EQ(loaded.adaptation.mode, AdaptationMode::kCombined);
  EXPECT_EQ(loaded.adaptation.sigma_r, 0.5);
  EXPECT_EQ(loaded.adaptation.coefficients.b, defaults.adaptation.coefficients.b);
  EXPECT_EQ(loaded.adaptation.c_virt_max, 70.34e3);
}

TEST(AdaptationConfigTest, RejectsConstantOutsideRange) {
  Root root;
  root.adaptation.f_stride_const = 2.0;
  const std::string text = ConfigToYaml(root);
  try {
    LoadConfigText<Root>(text, "bad.yaml");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("adaptation.f_stride_const"), std::string::npos)
        << e.what();
  }
}

TEST(AdaptationConfigTest, RejectsUnknownMode) {
  Root root;
  std::string text = ConfigToYaml(root);
  text.replace(text.find("combined"), 8, "hybrid");
  try {
    LoadConfigText<Root>(text, "bad.yaml");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'hybrid'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace weaver::adaptation
