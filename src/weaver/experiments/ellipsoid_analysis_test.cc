#include "weaver/experiments/ellipsoid_analysis.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace weaver::experiments {
namespace {

// Rounding of a few Jacobian and SVD evaluations.
constexpr double kRounding = 1e-9;

// The slope experiment's three sets.
std::vector<StrokeVariant> ThreeVariants() {
  StrokeVariant aligned{"aligned", {}, true};
  StrokeVariant vertical{"vertical", {}, true};
  vertical.inclination.foot_orientation = control::FootOrientationMode::kVertical;
  StrokeVariant none{"none", {}, false};
  return {aligned, vertical, none};
}

class EllipsoidAnalysisTest : public ::testing::Test {
 protected:
  model::RobotModel model_{model::RobotConfig{}};
};

const StrokeAnalysis& Find(const std::vector<StrokeAnalysis>& all, const std::string& variant,
                           double slope, LegId leg) {
  for (const auto& a : all) {
    if (a.variant == variant && a.slope_deg == slope && a.leg == leg) return a;
  }
  throw std::runtime_error("no stroke " + variant);
}

// Bounds that hold at every point: alignment is a |cosine|, (2) is the product of the singular
// values, and the torque per newton along gravity lies between the smallest and the largest
// singular value, at the smallest only when the strongest axis is along gravity.
TEST_F(EllipsoidAnalysisTest, EveryPointRespectsTheEllipsoidBounds) {
  StrokeRequest r;
  r.variants = ThreeVariants();
  r.slopes_deg = {0.0, 20.0, 30.0};
  for (const std::string profile : {"up", "cross"}) {
    r.profile = profile;
    const auto all = AnalyseStanceStrokes(model_, r);
    ASSERT_EQ(all.size(), 3u * 3u * 6u);
    for (const auto& a : all) {
      ASSERT_EQ(a.points.size(), 9u);
      EXPECT_DOUBLE_EQ(a.points.front().s, 0.08);
      EXPECT_DOUBLE_EQ(a.points.back().s, -0.08);
      for (const auto& p : a.points) {
        EXPECT_GE(p.alignment, 0.0);
        EXPECT_LE(p.alignment, 1.0 + kRounding);
        EXPECT_NEAR(p.volume, 4.0 / 3.0 * kPi * p.sigma.prod(), kRounding);
        EXPECT_GE(p.torque_per_newton, p.sigma.z() - kRounding);
        EXPECT_LE(p.torque_per_newton, p.sigma.x() + kRounding);
        EXPECT_NEAR(p.torque_per_newton, p.torque_per_newton_by_joint.norm(), kRounding);
        EXPECT_GE(p.ellipse_major, p.ellipse_minor);
        EXPECT_GT(p.ellipse_minor, 0.0);
      }
    }
  }
}

// The aligner maximises the alignment at the nominal stance foot; on level ground the mid
// stroke point is that foot, and the vertical tarsus is one of the candidates it beat.
TEST_F(EllipsoidAnalysisTest, AlignedFeetScoreAtLeastTheVerticalTarsusWhereAligned) {
  StrokeRequest r;
  r.variants = ThreeVariants();
  r.slopes_deg = {0.0};
  const auto all = AnalyseStanceStrokes(model_, r);
  for (LegId leg : kAllLegs) {
    const StrokePoint& aligned = Find(all, "aligned", 0.0, leg).points[4];
    const StrokePoint& vertical = Find(all, "vertical", 0.0, leg).points[4];
    EXPECT_DOUBLE_EQ(aligned.s, 0.0);
    EXPECT_EQ(aligned.status, kinematics::IkStatus::kReached);
    EXPECT_GE(aligned.alignment, vertical.alignment) << kLegNames[Idx(leg)];
  }
  // On level ground without inclination control the stance is the vertical set's.
  for (LegId leg : kAllLegs) {
    const auto& v = Find(all, "vertical", 0.0, leg);
    const auto& n = Find(all, "none", 0.0, leg);
    for (std::size_t k = 0; k < v.points.size(); ++k) {
      EXPECT_NEAR(v.points[k].alignment, n.points[k].alignment, kRounding);
      EXPECT_NEAR(v.points[k].volume, n.points[k].volume, kRounding);
    }
  }
}

// Up a slope the problem is mirror-symmetric about the x_B-z_B plane: a left leg and its right
// mirror give the same figures at every stroke point.
TEST_F(EllipsoidAnalysisTest, MirroredLegsGiveEqualFiguresUpASlope) {
  StrokeRequest r;
  r.variants = ThreeVariants();
  r.slopes_deg = {20.0};
  const auto all = AnalyseStanceStrokes(model_, r);
  const std::pair<LegId, LegId> mirrors[] = {{LegId::kLeftFront, LegId::kRightFront},
                                             {LegId::kLeftMiddle, LegId::kRightMiddle},
                                             {LegId::kLeftRear, LegId::kRightRear}};
  constexpr double kSearch = 1e-6;  // the aligner's pattern search ends at a step of ~1e-4 rad
  for (const auto& v : r.variants) {
    for (const auto& [left, right] : mirrors) {
      const auto& a = Find(all, v.name, 20.0, left);
      const auto& b = Find(all, v.name, 20.0, right);
      EXPECT_NEAR(a.orientation.delta, b.orientation.delta, kSearch) << v.name;
      for (std::size_t k = 0; k < a.points.size(); ++k) {
        EXPECT_NEAR(a.points[k].alignment, b.points[k].alignment, kSearch) << v.name << k;
        EXPECT_NEAR(a.points[k].volume, b.points[k].volume, kSearch) << v.name << k;
        EXPECT_NEAR(a.points[k].torque_per_newton, b.points[k].torque_per_newton, kSearch);
      }
    }
  }
}

// Tilting the body with the slope (inclination off) turns gravity away from the leg's strong
// axis: at 30 deg the vertical tarsus on a tilted body lines up worse than on level ground.
TEST_F(EllipsoidAnalysisTest, ASteeperSlopeWithoutInclinationControlAlignsWorse) {
  StrokeRequest r;
  r.variants = {ThreeVariants()[2]};
  r.slopes_deg = {0.0, 30.0};
  const auto all = AnalyseStanceStrokes(model_, r);
  double level = 0.0, steep = 0.0;
  for (LegId leg : kAllLegs) {
    level += Find(all, "none", 0.0, leg).alignment_mean;
    steep += Find(all, "none", 30.0, leg).alignment_mean;
  }
  EXPECT_LT(steep, level);
}

TEST_F(EllipsoidAnalysisTest, BadRequestsNameTheValue) {
  StrokeRequest r;
  r.variants = ThreeVariants();
  r.profile = "sideways";
  EXPECT_THROW(
      {
        try {
          AnalyseStanceStrokes(model_, r);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("'sideways'"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  r.profile = "up";
  r.slopes_deg = {75.0};
  EXPECT_THROW(AnalyseStanceStrokes(model_, r), std::invalid_argument);
  r.slopes_deg = {10.0};
  r.points = 1;
  EXPECT_THROW(AnalyseStanceStrokes(model_, r), std::invalid_argument);
}

TEST_F(EllipsoidAnalysisTest, JsonCarriesEveryStroke) {
  StrokeRequest r;
  r.variants = ThreeVariants();
  r.slopes_deg = {0.0, 30.0};
  r.legs = {LegId::kLeftMiddle};
  const auto all = AnalyseStanceStrokes(model_, r);
  const auto j = nlohmann::json::parse(StrokeAnalysesToJson(all, r));
  ASSERT_EQ(j["strokes"].size(), 6u);
  EXPECT_EQ(j["strokes"][0]["leg"], "LM");
  EXPECT_EQ(j["strokes"][0]["points"].size(), 9u);
  EXPECT_DOUBLE_EQ(j["strokes"][5]["points"][0]["alignment"].get<double>(),
                   all[5].points[0].alignment);
}

}  // namespace
}  // namespace weaver::experiments
