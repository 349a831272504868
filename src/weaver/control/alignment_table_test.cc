#include "weaver/control/alignment_table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "weaver/model/robot_model.h"

namespace weaver::control {
namespace {

// The inclination controller's aligner: the stance foot, reachable over the stroke's corners.
kinematics::ForceEllipsoidAligner StanceAligner(const model::RobotModel& model, LegId leg) {
  const Pose3 X_LB = model.X_BL(leg).inverse();
  const Vec3 p_BF = model.p_BF_stance(leg);
  std::vector<Vec3> corners;
  for (double sx : {-0.08, 0.08}) {
    for (double sz : {-0.03, 0.03}) corners.push_back(X_LB * (p_BF + Vec3(sx, 0.0, sz)));
  }
  return kinematics::ForceEllipsoidAligner(model.leg_geometry(), X_LB * p_BF, corners);
}

// |strongest force axis . g| at the stance foot, or -1 where the orientation misses the foot.
double Score(const model::RobotModel& model, LegId leg, const kinematics::FootOrientation& o,
             const Vec3& g_L) {
  const kinematics::IkResult ik =
      kinematics::SolveLegIk(model.leg_geometry(), model.p_LF_stance(leg), o);
  if (ik.status != kinematics::IkStatus::kReached) return -1.0;
  const kinematics::Manipulability m =
      kinematics::ComputeManipulability(kinematics::FootJacobian(model.leg_geometry(), ik.q));
  return std::abs(m.strongest_force_axis().dot(g_L.normalized()));
}

class AlignmentTableTest : public ::testing::Test {
 protected:
  model::RobotModel model_{model::RobotConfig{}};
  AlignmentTableRange range_{0.21, 0.21, 0.03};  // the shipped law's reference attitudes
  Vec3 GravityInLeg(LegId leg, double roll, double pitch) const {
    return model_.X_BL(leg).linear().transpose() * GravityInBody(roll, pitch);
  }
};

TEST_F(AlignmentTableTest, NodesSpanTheRangeNoFurtherApartThanTheStep) {
  const AlignmentTable t(StanceAligner(model_, LegId::kLeftFront),
                         model_.X_BL(LegId::kLeftFront).linear(), {0.21, 0.1, 0.03});
  EXPECT_EQ(t.roll_nodes(), 15);  // 0.42 / 0.03 = 14 cells
  EXPECT_EQ(t.pitch_nodes(), 8);  // 0.2 / 0.03 = 6.7, so 7 cells
  EXPECT_DOUBLE_EQ(t.roll_at(0), -0.21);
  EXPECT_NEAR(t.roll_at(t.roll_nodes() - 1), 0.21, 1e-12);
  EXPECT_NEAR(t.pitch_at(t.pitch_nodes() - 1), 0.1, 1e-12);
  EXPECT_LE(t.pitch_at(1) - t.pitch_at(0), 0.03);
  const AlignmentTable flat(StanceAligner(model_, LegId::kLeftFront),
                            model_.X_BL(LegId::kLeftFront).linear(), {0.0, 0.0, 0.03});
  EXPECT_EQ(flat.roll_nodes(), 1);
  EXPECT_EQ(flat.pitch_nodes(), 1);
}

TEST_F(AlignmentTableTest, NodesHoldTheExactSearchResult) {
  for (LegId leg : kAllLegs) {
    kinematics::ForceEllipsoidAligner aligner = StanceAligner(model_, leg);
    const AlignmentTable t(aligner, model_.X_BL(leg).linear(), range_);
    for (int i = 0; i < t.roll_nodes(); i += 3) {
      for (int j = 0; j < t.pitch_nodes(); j += 4) {
        const kinematics::FootOrientation exact =
            aligner.Solve(GravityInLeg(leg, t.roll_at(i), t.pitch_at(j)));
        const kinematics::FootOrientation o = t.Lookup(t.roll_at(i), t.pitch_at(j));
        EXPECT_EQ(o.delta, exact.delta) << kLegNames[Idx(leg)] << " node " << i << ", " << j;
        EXPECT_EQ(o.beta, exact.beta) << kLegNames[Idx(leg)] << " node " << i << ", " << j;
      }
    }
  }
}

// Between nodes the table loses little of the alignment the exact search finds, and its
// orientation still reaches the stance foot.
TEST_F(AlignmentTableTest, InterpolatedOrientationsScoreNearlyAsWellAsTheSearch) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.21, 0.21);
  int samples = 0, close = 0, missed = 0;
  double worst = 0.0;
  for (LegId leg : kAllLegs) {
    kinematics::ForceEllipsoidAligner aligner = StanceAligner(model_, leg);
    const AlignmentTable t(aligner, model_.X_BL(leg).linear(), range_);
    for (int k = 0; k < 100; ++k) {
      const double roll = u(rng), pitch = u(rng);
      const Vec3 g_L = GravityInLeg(leg, roll, pitch);
      const double exact = Score(model_, leg, aligner.Solve(g_L), g_L);
      const double table = Score(model_, leg, t.Lookup(roll, pitch), g_L);
      ++samples;
      if (table < 0.0) {
        ++missed;
        continue;
      }
      worst = std::max(worst, exact - table);
      if (exact - table <= 0.01) ++close;
    }
  }
  RecordProperty("worst_score_loss", std::to_string(worst));
  std::printf("score loss: worst %.4f, within 0.01: %d of %d, missed the foot: %d\n", worst, close,
              samples, missed);
  EXPECT_EQ(missed, 0);
  EXPECT_GE(close, samples * 98 / 100);
  EXPECT_LT(worst, 0.05);
}

// Small attitude changes give small orientation changes, except where a cell straddles two
// basins of the objective (the exact search jumps there as well).
TEST_F(AlignmentTableTest, LookupIsContinuousAwayFromBasinChanges) {
  for (LegId leg : kAllLegs) {
    kinematics::ForceEllipsoidAligner aligner = StanceAligner(model_, leg);
    const AlignmentTable t(aligner, model_.X_BL(leg).linear(), range_);
    int jumps = 0, exact_jumps = 0;
    for (double pitch : {-0.15, 0.0, 0.12}) {
      kinematics::FootOrientation last = t.Lookup(-0.21, pitch);
      kinematics::FootOrientation last_exact = aligner.Solve(GravityInLeg(leg, -0.21, pitch));
      for (double roll = -0.21; roll <= 0.21; roll += 0.002) {
        const kinematics::FootOrientation o = t.Lookup(roll, pitch);
        const kinematics::FootOrientation e = aligner.Solve(GravityInLeg(leg, roll, pitch));
        if (std::abs(o.delta - last.delta) + std::abs(o.beta - last.beta) > 0.02) ++jumps;
        if (std::abs(e.delta - last_exact.delta) + std::abs(e.beta - last_exact.beta) > 0.02) {
          ++exact_jumps;
        }
        last = o;
        last_exact = e;
      }
    }
    EXPECT_LE(jumps, exact_jumps) << kLegNames[Idx(leg)];
  }
}

TEST_F(AlignmentTableTest, ClampsToItsRangeAndReadsNonFiniteAsLevel) {
  const LegId leg = LegId::kRightRear;
  const AlignmentTable t(StanceAligner(model_, leg), model_.X_BL(leg).linear(), range_);
  EXPECT_EQ(t.Lookup(1.0, -3.0).delta, t.Lookup(0.21, -0.21).delta);
  EXPECT_EQ(t.Lookup(1.0, -3.0).beta, t.Lookup(0.21, -0.21).beta);
  EXPECT_EQ(t.Lookup(std::nan(""), INFINITY).delta, t.Lookup(0.0, 0.0).delta);
  EXPECT_EQ(t.Lookup(std::nan(""), INFINITY).beta, t.Lookup(0.0, 0.0).beta);
  const AlignmentTable empty;
  EXPECT_EQ(empty.Lookup(0.1, 0.1).delta, kinematics::FootOrientation{}.delta);
  EXPECT_EQ(empty.Lookup(0.1, 0.1).beta, kinematics::FootOrientation{}.beta);
}

}  // namespace
}  // namespace weaver::control
