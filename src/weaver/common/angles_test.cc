#include "weaver/common/angles.h"

#include <gtest/gtest.h>

#include <random>

namespace weaver {
namespace {

TEST(AnglesTest, WrapToPiStaysInHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapToPi(kPi), -kPi);
  EXPECT_DOUBLE_EQ(WrapToPi(-kPi), -kPi);
  EXPECT_NEAR(WrapToPi(3 * kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(WrapToPi(-0.1), -0.1, 1e-15);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  for (int i = 0; i < 1000; ++i) {
    const double a = u(rng);
    const double w = WrapToPi(a);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::remainder(a - w, 2 * kPi), 0.0, 1e-9);
  }
}

TEST(AnglesTest, RollPitchYawRoundTrip) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const RollPitchYaw rpy{u(rng), u(rng), 2 * u(rng)};
    const RollPitchYaw back = ToRollPitchYaw(FromRollPitchYaw(rpy));
    EXPECT_NEAR(back.roll, rpy.roll, 1e-12);
    EXPECT_NEAR(back.pitch, rpy.pitch, 1e-12);
    EXPECT_NEAR(back.yaw, rpy.yaw, 1e-12);
  }
}

}  // namespace
}  // namespace weaver
