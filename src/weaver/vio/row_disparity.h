#pragma once
/// The stereo front end's first guess of a feature's disparity: the integer shift along the
/// epipolar row (rectified images) whose patch has the least sum of absolute differences (SAD),
/// kept only when it is unique along the row and survives the round trip right-to-left. The
/// feature tracker then refines it with an affine patch (affine_patch_refiner.h).

#include <cstdint>
#include <vector>

namespace cv {
class Mat;
}  // namespace cv

namespace weaver::vio {

/// Outcome of ScanRowDisparity.
enum class RowScan : std::uint8_t {
  kMatched,      ///< a unique best match that survives the round trip
  kNoRoom,       ///< the patch or the disparity range does not fit the image (not a refusal)
  kAmbiguous,    ///< the best SAD does not beat every other but its neighbours by the margin
  kNoRoundTrip,  ///< the best match of the right patch back in the left image is elsewhere
};

/// What ScanRowDisparity searches [px].
struct RowScanWindow {
  int radius = 3;         ///< patch half size: the patch is (2 radius + 1)^2, radius <= 7
  int min_disparity = 0;  ///< disparity range of the rig, >= 0
  int max_disparity = 64;
  int lo = 0;               ///< disparities searched, within [min_disparity, max_disparity]
  int hi = 64;              ///<   (around a prior, say)
  double uniqueness = 0.1;  ///< best SAD x (1 + uniqueness) must stay below the runner-up's
};

/// Integer disparity of the left pixel (u, v) in `right` (8-bit gray images of one size):
/// on kMatched in `*disparity`. `sad`: scratch, reused (no allocation once large enough).
RowScan ScanRowDisparity(const cv::Mat& left, const cv::Mat& right, int u, int v,
                         const RowScanWindow& window, std::vector<std::uint16_t>* sad,
                         int* disparity);

}  // namespace weaver::vio
