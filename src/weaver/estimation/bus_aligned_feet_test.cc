#include "weaver/estimation/bus_aligned_feet.h"

#include <gtest/gtest.h>

#include <cmath>

namespace weaver::estimation {
namespace {

constexpr double kDt = 0.01;   // control tick [s]
constexpr double kBus = 0.02;  // bus period; feet 0-2 on the first bus, 3-5 half a period later

// Feet that move backwards in B at 0.25 m/s (the body walks forward), read by two staggered
// buses; the body yaws at 0.5 rad/s.
Vec3 FootAt(int i, double t) { return Vec3(0.1 * i - 0.25 * t, 0.05 * i, -0.1); }
double YawAt(double t) { return 0.5 * t; }

double LastReading(int i, double t) {
  const double phase = i < 3 ? 0.0 : 0.5 * kBus;
  return phase + std::floor((t - phase) / kBus + 1e-9) * kBus;
}

FootReadings ReadingsAt(double t) {
  FootReadings r;
  r.t = t;
  r.rpy_WB = RollPitchYaw{0.0, 0.0, YawAt(t)};
  for (int i = 0; i < kOdometryFeet; ++i) {
    const auto k = static_cast<std::size_t>(i);
    r.stamp[k] = LastReading(i, t);
    r.p_BF[k] = FootAt(i, r.stamp[k]);
    r.loaded[k] = true;
    r.stance[k] = true;
  }
  return r;
}

TEST(BusAlignedFeetTest, EveryFootIsGivenAtTheOlderBussInstant) {
  BusAlignedFeet aligner(0.1);
  LegInertialMeasurement m;
  int handed = 0;
  aligner.Update(ReadingsAt(0.0), &m);  // the first readings of both buses
  aligner.Update(ReadingsAt(kDt), &m);
  for (int k = 2; k < 40; ++k) {
    const double t = kDt * k;
    ASSERT_TRUE(aligner.Update(ReadingsAt(t), &m)) << "t " << t;
    ++handed;
    // The older bus was read one tick ago; every foot is where it was then.
    const double tau = t - kDt;
    EXPECT_NEAR(m.stamp, tau, 1e-9);
    EXPECT_NEAR(m.rpy_WB.yaw, YawAt(tau), 1e-9);
    for (int i = 0; i < kOdometryFeet; ++i) {
      const auto f = static_cast<std::size_t>(i);
      EXPECT_TRUE(m.stance[f]);
      EXPECT_LT((m.p_BF[f] - FootAt(i, tau)).norm(), 1e-9) << "foot " << i << " t " << t;
    }
  }
  EXPECT_EQ(handed, 38);
}

TEST(BusAlignedFeetTest, AFootIsOnTheGroundWhenInStanceAtTauAndLoadedByItsReadings) {
  BusAlignedFeet aligner(0.1);
  LegInertialMeasurement m;
  // Feet 0-2 are read at even hundredths, feet 3-5 at odd ones; foot 3 touches down between
  // its readings at 0.05 (unloaded) and 0.07 (loaded).
  FootReadings r = ReadingsAt(0.05);
  r.loaded[3] = false;
  aligner.Update(r, &m);
  r = ReadingsAt(0.06);
  r.loaded[3] = false;  // still its reading of 0.05
  ASSERT_TRUE(aligner.Update(r, &m));
  EXPECT_NEAR(m.stamp, 0.05, 1e-9);
  EXPECT_FALSE(m.stance[3]);
  ASSERT_TRUE(aligner.Update(ReadingsAt(0.07), &m));
  EXPECT_NEAR(m.stamp, 0.06, 1e-9);
  EXPECT_TRUE(m.stance[0]);   // read at 0.06, loaded
  EXPECT_FALSE(m.stance[3]);  // between an unloaded and a loaded reading
  ASSERT_TRUE(aligner.Update(ReadingsAt(0.08), &m));
  EXPECT_NEAR(m.stamp, 0.07, 1e-9);
  EXPECT_TRUE(m.stance[3]);
  // The gait's stance flag of tau decides, not the tick's: foot 4 leaves stance at 0.09.
  r = ReadingsAt(0.09);
  r.stance[4] = false;
  ASSERT_TRUE(aligner.Update(r, &m));
  EXPECT_NEAR(m.stamp, 0.08, 1e-9);
  EXPECT_TRUE(m.stance[4]);
  r = ReadingsAt(0.10);
  r.stance[4] = false;
  ASSERT_TRUE(aligner.Update(r, &m));
  EXPECT_NEAR(m.stamp, 0.09, 1e-9);
  EXPECT_FALSE(m.stance[4]);
  EXPECT_TRUE(m.stance[5]);
}

TEST(BusAlignedFeetTest, ASilentBusDoesNotHoldTheOtherFeetBack) {
  BusAlignedFeet aligner(0.05);
  LegInertialMeasurement m;
  for (int k = 2; k < 10; ++k) aligner.Update(ReadingsAt(kDt * k), &m);
  // The second bus falls silent at 0.09; after 0.05 s its feet are left out and tau follows
  // the first bus.
  for (int k = 10; k < 30; ++k) {
    FootReadings r = ReadingsAt(kDt * k);
    for (std::size_t i = 3; i < 6; ++i) {
      r.stamp[i] = 0.09;
      r.p_BF[i] = FootAt(static_cast<int>(i), 0.09);
    }
    const bool handed = aligner.Update(r, &m);
    if (k >= 16 && k % 2 == 0) {
      ASSERT_TRUE(handed) << k;
      EXPECT_NEAR(m.stamp, kDt * k, 1e-9);
      EXPECT_FALSE(m.stance[3]);
      EXPECT_TRUE(m.stance[0]);
    }
  }
}

TEST(BusAlignedFeetTest, ReadingsWithoutStampsAreTakenAsReadAtTheTick) {
  BusAlignedFeet aligner(0.1);
  LegInertialMeasurement m;
  FootReadings r = ReadingsAt(0.5);
  r.stamp.fill(-std::numeric_limits<double>::infinity());
  ASSERT_TRUE(aligner.Update(r, &m));
  EXPECT_DOUBLE_EQ(m.stamp, 0.5);
  EXPECT_EQ(m.p_BF[4], r.p_BF[4]);
  r.t = 0.51;
  ASSERT_TRUE(aligner.Update(r, &m));
  EXPECT_DOUBLE_EQ(m.stamp, 0.51);
}

// The point of it: the leg odometry on staggered buses keeps the body's whole motion where
// tick-by-tick differencing of mixed-age feet does not.
TEST(BusAlignedFeetTest, TheLegOdometryOnAlignedFeetKeepsTheWholeMotion) {
  // A tripod walk in B: feet 0, 2, 4 on the ground for 0.27 s of every 0.5 s, feet 1, 3, 5
  // for the other half and the same overlap (both tripods down for 0.02 s at each change); a
  // foot on the ground moves back at the body speed, one in the air forward.
  constexpr double v = 0.25;
  const auto stance_of = [](int i, double t) {
    const double s = std::fmod(t + 1e-9 + (i % 2 == 0 ? 0.0 : 0.25), 0.5);
    return s < 0.27 - 1e-6;
  };
  std::array<double, kOdometryFeet> x{};
  for (int i = 0; i < kOdometryFeet; ++i) x[static_cast<std::size_t>(i)] = 0.03 * i;
  std::array<Vec3, kOdometryFeet> held{};
  std::array<bool, kOdometryFeet> held_ground{};
  std::array<double, kOdometryFeet> held_stamp{};
  BusAlignedFeet aligner(0.1);
  LegInertialOdometry aligned;
  LegInertialOdometry raw;
  aligned.Reset(PoseEstimate{});
  raw.Reset(PoseEstimate{});
  const int ticks = 400;
  for (int k = 0; k <= ticks; ++k) {
    const double t = kDt * k;
    FootReadings r;
    r.t = t;
    for (int i = 0; i < kOdometryFeet; ++i) {
      const auto f = static_cast<std::size_t>(i);
      if (k > 0) x[f] += (stance_of(i, t) ? -v : 0.6 * v) * kDt;
      const double phase = i < 3 ? 0.0 : kDt;
      if (std::abs(std::fmod(t - phase + 1.0, kBus)) < 1e-6 ||
          std::abs(std::fmod(t - phase + 1.0, kBus) - kBus) < 1e-6) {
        held[f] = Vec3(x[f], 0.1 * i, -0.1);
        held_ground[f] = stance_of(i, t);
        held_stamp[f] = t;
      }
      r.stamp[f] = held_stamp[f];
      r.p_BF[f] = held[f];
      r.loaded[f] = held_ground[f];
      r.stance[f] = stance_of(i, t);
    }
    LegInertialMeasurement m;
    if (aligner.Update(r, &m)) aligned.Update(m);
    LegInertialMeasurement now;
    now.stamp = t;
    now.p_BF = r.p_BF;
    for (std::size_t f = 0; f < now.stance.size(); ++f) now.stance[f] = r.loaded[f] && r.stance[f];
    raw.Update(now);
  }
  const double walked = v * kDt * (ticks - 1);  // the aligned odometry ends a tick behind
  EXPECT_NEAR(aligned.estimate().p_WB.x(), walked, 0.01 * walked);
  // Differencing mixed-age feet tick by tick loses more than 2 % of it.
  EXPECT_LT(raw.estimate().p_WB.x(), 0.98 * v * kDt * ticks) << "raw " << raw.estimate().p_WB.x();
}

}  // namespace
}  // namespace weaver::estimation
