#include "weaver/control/impedance_controller.h"

#include <gtest/gtest.h>

#include <cmath>

namespace weaver::control {
namespace {

// One third of the robot's weight (10.3 kg) on one tripod foot [N].
constexpr double kForce = 33.7;

// Analytic step response of (10) from rest under a constant force (underdamped D < 1).
double AnalyticDz(const ImpedanceConfig& c, double c_virt, double force, double t) {
  const double w0 = c.omega0;
  const double d = c.damping_ratio;
  const double wd = w0 * std::sqrt(1.0 - d * d);
  const double x_static = -force / c_virt;
  return x_static * (1.0 - std::exp(-d * w0 * t) *
                               (std::cos(wd * t) + d / std::sqrt(1.0 - d * d) * std::sin(wd * t)));
}

double SimulateError(double dt, double t_end) {
  const ImpedanceConfig config;
  ImpedanceController imp(config);
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int i = 0; i < steps; ++i) imp.Update(kForce, dt);
  return std::abs(imp.dz() - AnalyticDz(config, config.c_virt, kForce, steps * dt));
}

TEST(ImpedanceControllerTest, DerivedMassAndDamper) {
  const ImpedanceConfig config;
  ImpedanceController imp(config);
  for (double c : {750.0, 1060.0, 70340.0}) {
    ASSERT_TRUE(imp.SetStiffness(c));
    EXPECT_NEAR(std::sqrt(imp.c_virt() / imp.m_virt()), config.omega0, 1e-12);
    EXPECT_NEAR(imp.b_virt() / (2.0 * std::sqrt(imp.m_virt() * imp.c_virt())), config.damping_ratio,
                1e-12);
  }
  EXPECT_FALSE(imp.SetStiffness(0.0));
  EXPECT_FALSE(imp.SetStiffness(std::nan("")));
  EXPECT_DOUBLE_EQ(imp.c_virt(), 70340.0);
}

TEST(ImpedanceControllerTest, StepResponseMatchesAnalyticSolution) {
  const ImpedanceConfig config;
  ImpedanceController imp(config);
  constexpr double kDt = 0.01;  // 100 Hz control tick
  // RK4's global error grows as (w0 dt)^4: about 1e-5 of the static deflection at the
  // configured w0 (5.6 rad/s, w0 dt = 0.056); allow twice that.
  const double kTolerance = 2.0 * std::pow(config.omega0 * kDt, 4) * kForce / config.c_virt;
  double max_abs = 0.0;
  for (int i = 1; i <= 1500; ++i) {
    EXPECT_EQ(imp.Update(kForce, kDt), ImpedanceStatus::kOk);
    EXPECT_NEAR(imp.dz(), AnalyticDz(config, config.c_virt, kForce, i * kDt), kTolerance);
    max_abs = std::max(max_abs, std::abs(imp.dz()));
  }
  // Underdamped: the response overshoots the static deflection (by exp(-pi D/sqrt(1-D^2))).
  const double x_static = kForce / config.c_virt;
  EXPECT_NEAR(max_abs / x_static - 1.0, std::exp(-kPi * 0.7 / std::sqrt(1.0 - 0.49)), 1e-4);
}

TEST(ImpedanceControllerTest, Rk4ConvergesWithFourthOrder) {
  // Coarse steps so the truncation error is far above rounding: w0 dt = 0.445, 0.22, 0.11
  // (inside RK4's stability limit of 2.8), over 5.3 natural periods.
  const double unit = 1.0 / ImpedanceConfig{}.omega0;
  const double e1 = SimulateError(0.445 * unit, 5.34 * unit);
  const double e2 = SimulateError(0.2225 * unit, 5.34 * unit);
  const double e3 = SimulateError(0.11125 * unit, 5.34 * unit);
  EXPECT_GT(e1 / e2, 12.0);
  EXPECT_LT(e1 / e2, 20.0);
  EXPECT_GT(e2 / e3, 13.0);
  EXPECT_LT(e2 / e3, 19.0);
}

TEST(ImpedanceControllerTest, StaticDeflectionIsMinusForceOverStiffness) {
  ImpedanceController imp(ImpedanceConfig{});
  // 60 s = 37 decay time constants 1/(D w0).
  for (int i = 0; i < 6000; ++i) imp.Update(kForce, 0.01);
  EXPECT_NEAR(imp.dz(), -kForce / 1060.0, 1e-12);
  // (11): the foot is raised by the deflection (positive F_z pushes it up).
  const Vec3 p_d = imp.Apply(Vec3(0.2, 0.01, -0.22));
  EXPECT_NEAR(p_d.z(), -0.22 + kForce / 1060.0, 1e-12);
  EXPECT_EQ(p_d.x(), 0.2);
  EXPECT_EQ(p_d.y(), 0.01);
}

TEST(ImpedanceControllerTest, DeflectionIsBounded) {
  const ImpedanceConfig config;
  ImpedanceController imp(config);
  bool clamped = false;
  for (int i = 0; i < 2000; ++i) {
    clamped = clamped || imp.Update(500.0, 0.01) == ImpedanceStatus::kClamped;
    EXPECT_LE(std::abs(imp.dz()), config.max_deflection);
  }
  EXPECT_TRUE(clamped);
  EXPECT_DOUBLE_EQ(imp.dz(), -config.max_deflection);
  EXPECT_EQ(imp.dz_dot(), 0.0);
  // A pull the other way leaves the bound smoothly.
  imp.Update(-500.0, 0.01);
  EXPECT_GT(imp.dz(), -config.max_deflection);
}

TEST(ImpedanceControllerTest, StiffnessChangeKeepsStateContinuous) {
  const ImpedanceConfig config;
  ImpedanceController imp(config);
  constexpr double kDt = 0.01;
  for (int i = 0; i < 150; ++i) imp.Update(kForce, kDt);
  const double dz = imp.dz();
  const double dz_dot = imp.dz_dot();
  ASSERT_TRUE(imp.SetStiffness(70.34e3));  // Table 2 extreme
  EXPECT_EQ(imp.dz(), dz);
  EXPECT_EQ(imp.dz_dot(), dz_dot);
  imp.Update(kForce, kDt);
  // The next tick moves by about dz_dot dt plus a second-order term: no jump.
  const double w0 = config.omega0;
  const double accel_bound =
      2.0 * (kForce / imp.m_virt() + 2 * config.damping_ratio * w0 * std::abs(dz_dot) +
             w0 * w0 * std::abs(dz));
  EXPECT_LE(std::abs(imp.dz() - dz), std::abs(dz_dot) * kDt + accel_bound * kDt * kDt);
}

TEST(ImpedanceControllerTest, RejectsBadInput) {
  ImpedanceController imp(ImpedanceConfig{});
  imp.Update(kForce, 0.01);
  const double dz = imp.dz();
  EXPECT_EQ(imp.Update(std::nan(""), 0.01), ImpedanceStatus::kInputRejected);
  EXPECT_EQ(imp.Update(kForce, 0.0), ImpedanceStatus::kInputRejected);
  EXPECT_EQ(imp.dz(), dz);
  imp.Reset();
  EXPECT_EQ(imp.dz(), 0.0);
}

}  // namespace
}  // namespace weaver::control
