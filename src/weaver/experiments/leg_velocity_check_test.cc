#include "weaver/experiments/leg_velocity_check.h"

#include <gtest/gtest.h>

#include <cmath>

namespace weaver::experiments {
namespace {

// A body walking at 0.3 m/s along a heading of 30 degrees; 100 Hz ticks.
Pose3 TruthAt(double t) {
  Pose3 X = Pose3::Identity();
  const double yaw = 30.0 * M_PI / 180.0;
  X.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  X.translation() = Vec3(std::cos(yaw), std::sin(yaw), 0.0) * 0.3 * t;
  return X;
}

// The legs report `scale` times the true forward speed and a sideways offset, every 0.2 s
// over the 0.1 s that ends at that tick.
LegVelocityFigures Check(double scale, double lateral) {
  LegVelocityCheck check;
  vio::LegVelocity last;
  std::uint64_t queued = 0;
  for (int i = 0; i <= 300; ++i) {
    const double t = 0.01 * i;
    if (i >= 20 && i % 20 == 0) {
      last.span = 0.1;
      last.stamp = t - 0.05;
      last.v_WB_B = Vec3(0.3 * scale, lateral, 0.0);
      ++queued;
    }
    check.Tick(t, TruthAt(t), last, queued);
  }
  return check.figures();
}

TEST(LegVelocityCheckTest, ExactLegsHaveNoErrorInTheirOwnBodyFrame) {
  const LegVelocityFigures f = Check(1.0, 0.0);
  EXPECT_EQ(f.checked, 15u);
  EXPECT_NEAR(f.bias.norm(), 0.0, 1e-9);
  EXPECT_NEAR(f.rms.norm(), 0.0, 1e-9);
  EXPECT_NEAR(f.truth_forward, 0.3, 1e-9);
  EXPECT_NEAR(f.forward_ratio(), 1.0, 1e-9);
}

TEST(LegVelocityCheckTest, ASlowAndSidewaysBiasIsMeasuredPerAxis) {
  const LegVelocityFigures f = Check(0.9, 0.02);
  EXPECT_NEAR(f.bias.x(), -0.03, 1e-9);
  EXPECT_NEAR(f.bias.y(), 0.02, 1e-9);
  EXPECT_NEAR(f.rms.x(), 0.03, 1e-9);
  EXPECT_NEAR(f.forward_ratio(), 0.9, 1e-9);
}

TEST(LegVelocityCheckTest, AVelocityWhoseIntervalIsOutOfTheHistoryIsNotCompared) {
  LegVelocityCheck check;
  vio::LegVelocity last;
  last.span = 0.1;
  last.stamp = -5.0;  // long before the first tick
  check.Tick(0.0, TruthAt(0.0), last, 1);
  check.Tick(0.01, TruthAt(0.01), last, 1);
  EXPECT_EQ(check.figures().checked, 0u);
  EXPECT_TRUE(std::isnan(check.figures().forward_ratio()));
}

}  // namespace
}  // namespace weaver::experiments
