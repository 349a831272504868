#include "weaver/sim/power.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace weaver::sim {
namespace {

// Hand computations are carried to 6 significant digits.
constexpr double kHandTol = 1e-4;

TEST(PowerTest, ComputersAndServosThroughRegulator) {
  const PowerBreakdown p = ComputeBatteryPower(PowerConfig{}, 45.0);
  EXPECT_DOUBLE_EQ(p.computers, 100.0);  // 2 x 50 W
  EXPECT_DOUBLE_EQ(p.servos, 45.0);
  EXPECT_NEAR(p.total, 150.0, 1e-12);  // 100 + 45 / 0.9
  EXPECT_DOUBLE_EQ(p.voltage, 25.9);
  EXPECT_NEAR(p.current, 5.79151, kHandTol);  // 150 / 25.9
  EXPECT_NEAR(p.voltage * p.current, p.total, 1e-12);
}

TEST(PowerTest, ComputerCountIsConfigurable) {
  PowerConfig c;
  c.computers = 1;
  c.computer_power = 30.0;
  c.regulator_efficiency = 1.0;
  EXPECT_NEAR(ComputeBatteryPower(c, 10.0).total, 40.0, 1e-12);
}

TEST(PowerTest, InstantaneousCotIsUiOverMgv) {
  // 150 W / (10.3 kg * 9.81 m/s^2 * 0.1 m/s) = 150 / 10.1043
  EXPECT_NEAR(InstantaneousCot(25.9, 150.0 / 25.9, 10.3, 0.1), 14.8452, kHandTol);
  EXPECT_TRUE(std::isinf(InstantaneousCot(25.9, 5.0, 10.3, 0.0)));
}

TEST(PowerTest, AveragedCotUsesMeanPowerAndMeanSpeed) {
  // Mean power 150 W; 0.5 m in 5 s is 0.1 m/s: the same figure as above.
  const std::array<double, 3> samples = {140.0, 150.0, 160.0};
  EXPECT_NEAR(AveragedCot(samples, 10.3, 0.5, 5.0), 14.8452, kHandTol);
  EXPECT_TRUE(std::isinf(AveragedCot(samples, 10.3, 0.0, 5.0)));
  EXPECT_TRUE(std::isinf(AveragedCot(std::span<const double>(), 10.3, 0.5, 5.0)));
}

}  // namespace
}  // namespace weaver::sim
