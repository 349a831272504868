#include "weaver/perception/dem.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "weaver/common/angles.h"

namespace weaver::perception {
namespace {

// Rounding only.
constexpr double kExact = 1e-9;

// A dense cloud of the plane z_G = z at `per_cell` x `per_cell` points per cell, given in G
// (X_GC = identity).
std::vector<Vec3> PlaneCloud(const DemConfig& config, double z, int per_cell) {
  std::vector<Vec3> points;
  const double step = config.cell_size / per_cell;
  for (double x = config.x_min + 0.5 * step; x < config.x_min + config.length; x += step) {
    for (double y = config.y_centre - 0.5 * config.width + 0.5 * step;
         y < config.y_centre + 0.5 * config.width; y += step) {
      points.emplace_back(x, y, z);
    }
  }
  return points;
}

TEST(Dem, GravityAlignedPoseRemovesRollAndPitchOnly) {
  const Pose3 X_BC = Pose3(Eigen::Translation3d(0.19, 0.05, 0.06) *
                           Eigen::AngleAxisd(0.3, Vec3(0.2, 1.0, -0.4).normalized()));
  const RollPitchYaw rpy{0.1, -0.2, 0.8};
  const Mat3 R_WB = FromRollPitchYaw(rpy);
  const Pose3 X_GC = GravityAlignedCameraPose(X_BC, rpy.roll, rpy.pitch);
  // G is W rotated by the yaw only (same origin as B): R_WG X_GC = R_WB X_BC.
  const Mat3 R_WG = Eigen::AngleAxisd(rpy.yaw, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 p_C(0.3, -0.2, -0.7);
  EXPECT_TRUE((R_WG * (X_GC * p_C)).isApprox(R_WB * (X_BC * p_C), kExact));
}

TEST(Dem, DenseFlatCloudGivesAFullFlatGrid) {
  const DemConfig config;
  Dem dem(config);
  EXPECT_EQ(dem.nx(), 25);
  EXPECT_EQ(dem.ny(), 20);
  dem.Build(PlaneCloud(config, -0.22, 2), Pose3::Identity());
  EXPECT_NEAR(dem.valid_fraction(), 1.0, kExact);
  EXPECT_NEAR(dem.measured_fraction(), 1.0, kExact);
  for (int iy = 0; iy < dem.ny(); ++iy) {
    for (int ix = 0; ix < dem.nx(); ++ix) EXPECT_NEAR(dem.height(ix, iy), -0.22, kExact);
  }
}

TEST(Dem, SparseCellsAreInvalidNotZero) {
  DemConfig config;
  config.min_points = 5;  // 2 x 2 = 4 points per cell are too few
  Dem dem(config);
  dem.Build(PlaneCloud(config, -0.22, 2), Pose3::Identity());
  EXPECT_EQ(dem.valid_fraction(), 0.0);
  EXPECT_EQ(dem.state(3, 3), DemCell::kEmpty);
}

TEST(Dem, SmallHolesAreFilledLargeOnesAreNot) {
  const DemConfig config;
  Dem dem(config);
  std::vector<Vec3> points;
  for (const Vec3& p : PlaneCloud(config, -0.2, 2)) {
    const int ix = static_cast<int>((p.x() - config.x_min) / config.cell_size);
    const int iy = static_cast<int>((p.y() + 0.5 * config.width) / config.cell_size);
    const bool single_hole = ix == 5 && iy == 5;
    const bool big_hole = ix >= 12 && ix < 18 && iy >= 10 && iy < 16;
    if (!single_hole && !big_hole) points.push_back(p);
  }
  dem.Build(points, Pose3::Identity());
  EXPECT_EQ(dem.state(5, 5), DemCell::kFilled);
  EXPECT_NEAR(dem.height(5, 5), -0.2, kExact);
  EXPECT_EQ(dem.state(15, 13), DemCell::kEmpty);
  EXPECT_LT(dem.measured_fraction(), dem.valid_fraction());
  EXPECT_LT(dem.valid_fraction(), 1.0);
}

TEST(Dem, OutliersAndNonFinitePointsAreIgnored) {
  const DemConfig config;
  Dem dem(config);
  std::vector<Vec3> points = PlaneCloud(config, -0.2, 2);
  const std::size_t inside = points.size();
  points.emplace_back(0.5, 0.0, 3.0);
  points.emplace_back(0.5, 0.0, std::nan(""));
  points.emplace_back(10.0, 0.0, -0.2);
  dem.Build(points, Pose3::Identity());
  EXPECT_EQ(static_cast<std::size_t>(dem.points_in_patch()), inside);
  EXPECT_NEAR(dem.height(7, 10), -0.2, kExact);
}

TEST(Dem, CameraPoseMovesPointsIntoG) {
  const DemConfig config;
  Dem dem(config);
  // Points given in a frame C that is G shifted up by 0.3 m.
  Pose3 X_GC = Pose3::Identity();
  X_GC.translation() = Vec3(0.0, 0.0, 0.3);
  dem.Build(PlaneCloud(config, -0.5, 2), X_GC);
  EXPECT_NEAR(dem.height(0, 0), -0.2, kExact);
}

}  // namespace
}  // namespace weaver::perception
