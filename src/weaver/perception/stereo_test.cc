#include "weaver/perception/stereo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "weaver/common/angles.h"

namespace weaver::perception {
namespace {

// Rounding only.
constexpr double kExact = 1e-9;

// Left camera of the simulator's mount (sim/camera_config.h) on a body 0.22 m above the
// ground plane z_W = 0, so the camera is 0.28 m high, 0.70 rad down.
Pose3 GroundCameraPose() {
  Pose3 X_WB = Pose3::Identity();
  X_WB.translation() = Vec3(0.0, 0.0, 0.22);
  return X_WB * CameraPoseInBody(Vec3(0.19, 0.05, 0.06), 0.70);
}

TEST(Stereo, IntrinsicsFromFovyMatchTheRenderer) {
  const StereoIntrinsics k = IntrinsicsFromFovy(320, 240, DegToRad(60.0), 0.1);
  EXPECT_NEAR(k.fy, 120.0 / std::tan(DegToRad(30.0)), kExact);
  EXPECT_NEAR(k.fx, k.fy, kExact);
  EXPECT_NEAR(k.cx, 159.5, kExact);
  EXPECT_NEAR(k.cy, 119.5, kExact);
}

TEST(Stereo, CameraPoseLooksForwardAndDown) {
  const Pose3 level = CameraPoseInBody(Vec3(0.19, 0.0, 0.06), 0.0);
  EXPECT_TRUE((level.linear() * -Vec3::UnitZ()).isApprox(Vec3::UnitX(), kExact));
  EXPECT_TRUE((level.linear() * Vec3::UnitY()).isApprox(Vec3::UnitZ(), kExact));
  const Pose3 down = CameraPoseInBody(Vec3::Zero(), 0.7);
  const Vec3 view_B = down.linear() * -Vec3::UnitZ();
  EXPECT_NEAR(view_B.x(), std::cos(0.7), kExact);
  EXPECT_NEAR(view_B.z(), -std::sin(0.7), kExact);
  EXPECT_NEAR(down.linear().determinant(), 1.0, kExact);
}

TEST(Stereo, TexturedGroundPlaneGivesItsDepth) {
  const StereoIntrinsics k = IntrinsicsFromFovy(320, 240, 1.0472, 0.1);
  const Pose3 X_WC = GroundCameraPose();
  std::vector<std::uint8_t> left, right;
  RenderPlaneStereoPair(k, X_WC, 3, 0.005, &left, &right);
  StereoMatcher matcher{StereoConfig{}};
  ASSERT_EQ(matcher.Match({left.data(), right.data(), 1, false}, k), StereoStatus::kOk);
  // The left 96 columns have no match range; most of the rest sees the ground.
  EXPECT_GT(matcher.valid_fraction(), 0.55);
  ASSERT_FALSE(matcher.points_C().empty());

  // Heights of the cloud above the true plane: SGBM's sub-pixel error at 0.3-1.5 m gives a
  // few millimetres; 90 % of the points must lie within 1 cm.
  std::vector<double> errors;
  for (const Vec3& p_C : matcher.points_C()) errors.push_back(std::abs((X_WC * p_C).z()));
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.003);
  EXPECT_LT(errors[errors.size() * 9 / 10], 0.01);

  // Disparity is flagged -1 where invalid and positive elsewhere.
  for (const float d : matcher.disparity()) EXPECT_TRUE(d == -1.0f || d > 0.0f);
}

TEST(Stereo, UniformOrBlackPairHasNoValidPixels) {
  const StereoIntrinsics k = IntrinsicsFromFovy(320, 240, 1.0472, 0.1);
  StereoMatcher matcher{StereoConfig{}};
  for (const std::uint8_t value : {std::uint8_t{0}, std::uint8_t{128}}) {
    const std::vector<std::uint8_t> image(320 * 240, value);
    ASSERT_EQ(matcher.Match({image.data(), image.data(), 1, false}, k), StereoStatus::kOk);
    EXPECT_LT(matcher.valid_fraction(), 0.01);
  }
}

TEST(Stereo, BadInputIsRejected) {
  const StereoIntrinsics k = IntrinsicsFromFovy(320, 240, 1.0472, 0.1);
  StereoMatcher matcher{StereoConfig{}};
  const std::vector<std::uint8_t> image(320 * 240, 0);
  EXPECT_EQ(matcher.Match({nullptr, image.data(), 1, false}, k), StereoStatus::kBadInput);
  EXPECT_EQ(matcher.Match({image.data(), image.data(), 2, false}, k), StereoStatus::kBadInput);
  StereoIntrinsics zero = k;
  zero.fx = 0.0;
  EXPECT_EQ(matcher.Match({image.data(), image.data(), 1, false}, zero), StereoStatus::kBadInput);
  EXPECT_TRUE(matcher.points_C().empty());
  EXPECT_EQ(matcher.valid_fraction(), 0.0);
}

TEST(Stereo, RgbAndBottomUpInputsMatchLikeGray) {
  const StereoIntrinsics k = IntrinsicsFromFovy(320, 240, 1.0472, 0.1);
  std::vector<std::uint8_t> left, right;
  RenderPlaneStereoPair(k, GroundCameraPose(), 5, 0.005, &left, &right);
  StereoMatcher gray{StereoConfig{}};
  ASSERT_EQ(gray.Match({left.data(), right.data(), 1, false}, k), StereoStatus::kOk);

  // Equal R, G, B convert back to the same gray; rows reversed undo bottom_up.
  std::vector<std::uint8_t> left_rgb, right_rgb;
  for (int v = 239; v >= 0; --v) {
    for (int u = 0; u < 320; ++u) {
      for (int ch = 0; ch < 3; ++ch) {
        left_rgb.push_back(left[static_cast<std::size_t>(v * 320 + u)]);
        right_rgb.push_back(right[static_cast<std::size_t>(v * 320 + u)]);
      }
    }
  }
  StereoMatcher rgb{StereoConfig{}};
  ASSERT_EQ(rgb.Match({left_rgb.data(), right_rgb.data(), 3, true}, k), StereoStatus::kOk);
  EXPECT_EQ(rgb.disparity(), gray.disparity());
  EXPECT_EQ(rgb.points_C().size(), gray.points_C().size());
}

}  // namespace
}  // namespace weaver::perception
