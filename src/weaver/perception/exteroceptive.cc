#include "weaver/perception/exteroceptive.h"

#include <cmath>

namespace weaver::perception {

ExteroceptivePerception::ExteroceptivePerception(const ExteroceptiveConfig& config)
    : config_(config),
      stereo_(config.stereo),
      dem_(config.dem),
      extractor_(config.features, config.dem) {}

ExteroceptivePerception::~ExteroceptivePerception() = default;

ExteroceptiveResult ExteroceptivePerception::Process(const StereoImages& images,
                                                     const StereoIntrinsics& intrinsics,
                                                     const Pose3& X_BC, const RollPitchYaw& rpy_WB,
                                                     const Vec3& p_WB, double stamp) {
  ExteroceptiveResult result;
  result.stamp = stamp;
  const bool pose_ok = X_BC.matrix().allFinite() && p_WB.allFinite() &&
                       std::isfinite(rpy_WB.roll) && std::isfinite(rpy_WB.pitch) &&
                       std::isfinite(rpy_WB.yaw);

  // Stereo -> cloud in C -> DEM in G. A failed match or a bad pose leaves an empty DEM.
  const bool stereo_ok = stereo_.Match(images, intrinsics) == StereoStatus::kOk;
  result.stereo_valid_fraction = stereo_.valid_fraction();
  if (stereo_ok && pose_ok) {
    dem_.Build(stereo_.points_C(), GravityAlignedCameraPose(X_BC, rpy_WB.roll, rpy_WB.pitch));
  } else {
    dem_.Clear();
  }
  result.valid_fraction = dem_.valid_fraction();
  result.measured_fraction = dem_.measured_fraction();

  // Features -> (12), (13); both are bounded even for a nearly empty DEM.
  features_ = extractor_.Compute(dem_);
  result.features = features_.f;
  const TerrainParameterWeights weights = config_.weights();
  result.r_e = RoughnessParameter(features_, weights);
  result.h_e = StepHeightParameter(features_, weights);
  result.valid =
      stereo_ok && pose_ok && features_.ok && dem_.valid_fraction() >= config_.min_valid_fraction;

  // Footprint of the DEM grid in W (G shares the body's position and yaw).
  const double c = dem_.cell_size();
  const double half_length = 0.5 * dem_.nx() * c;
  const double half_width = 0.5 * dem_.ny() * c;
  const Vec2 centre_G(dem_.x(0) - 0.5 * c + half_length, dem_.y(0) - 0.5 * c + half_width);
  const double cy = std::cos(rpy_WB.yaw);
  const double sy = std::sin(rpy_WB.yaw);
  result.patch.centre_W = Vec2(p_WB.x() + cy * centre_G.x() - sy * centre_G.y(),
                               p_WB.y() + sy * centre_G.x() + cy * centre_G.y());
  result.patch.yaw = rpy_WB.yaw;
  result.patch.half_length = half_length;
  result.patch.half_width = half_width;
  return result;
}

}  // namespace weaver::perception
