#pragma once
/// Headless rendering of the stereo pair (sec 3.1) from the visual model: the physics MJCF plus
/// decoration (grass, see grass.h). The world copies the robot pose into it once per camera
/// frame; only kinematics runs on the visual model.
///
/// GL context (gl_context.h): EGL surfaceless (EGL_PLATFORM_SURFACELESS_MESA), falling back to
/// OSMesa. Both are loaded at run time with dlopen, so nothing GL is linked; set WEAVER_GL=egl or
/// WEAVER_GL=osmesa to force one. Without either, Create fails with a message and the rest of the
/// simulator runs.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "weaver/common/types.h"
#include "weaver/model/camera.h"
#include "weaver/sim/camera_config.h"
#include "weaver/sim/mujoco_fwd.h"

namespace weaver::sim {

struct Terrain;

/// Names of the two cameras the visual MJCF must contain (fixed to the camera mount). MuJoCo
/// cameras look along their -z axis with y up; the left one is at +baseline/2 along the mount's
/// y axis (left of the robot), the right one at -baseline/2.
inline constexpr const char* kLeftCameraName = "stereo_left";
/// Name of the right camera in the visual MJCF.
inline constexpr const char* kRightCameraName = "stereo_right";

/// Pinhole intrinsics [px] of both cameras (model/camera.h: OpenCV pixel convention, square
/// pixels from the vertical field of view, principal point at the image centre).
using CameraIntrinsics = model::StereoIntrinsics;

/// One rendered stereo pair. Images are row-major, top row first (already flipped from GL).
struct StereoFrame {
  int width = 0;                        ///< [px]
  int height = 0;                       ///< [px]
  std::vector<std::uint8_t> left_rgb;   ///< width*height*3, RGB
  std::vector<std::uint8_t> right_rgb;  ///< width*height*3, RGB
  /// Depth of the left image [m] along the optical axis (z of C, not the ray length); the far
  /// plane distance where nothing was hit. Left as it was when depth is off (set_left_depth).
  std::vector<float> left_depth;
  double stamp = 0.0;           ///< simulation time of the pose [s]
  CameraIntrinsics intrinsics;  ///< same for both cameras
  /// Camera poses in W at render time. C is the optical frame: x right, y down, z forward
  /// (the MuJoCo camera frame rotated by pi about its x axis).
  Pose3 X_WC_left = Pose3::Identity();
  Pose3 X_WC_right = Pose3::Identity();  ///< right camera, same convention
};

/// Renders stereo pairs of a visual model (MuJoCo `mjr_*`) offscreen.
class StereoRenderer {
 public:
  /// Loads `visual_mjcf`, fills its terrain from `terrain` (if given; FillVisualTerrain),
  /// sizes the offscreen buffer to the camera, sets both cameras' fovy from `camera` and the
  /// clip planes from camera.near / camera.far, turns shadows, reflections and skybox off and
  /// shows the grass group. Returns nullptr and sets *error if the model does not load, a camera
  /// is missing or no GL context can be made.
  static std::unique_ptr<StereoRenderer> Create(const std::string& visual_mjcf,
                                                const CameraConfig& camera, const Terrain* terrain,
                                                std::string* error);
  /// Releases the GL context and the visual model.
  ~StereoRenderer();
  StereoRenderer(const StereoRenderer&) = delete;
  StereoRenderer& operator=(const StereoRenderer&) = delete;

  /// Copies the generalised positions (nq must equal the visual model's nq) into the visual
  /// model, runs kinematics and renders both cameras into *out (buffers are reused). stamp is
  /// left at 0; the overload below sets it. False (see error()) on a size mismatch.
  bool Render(const double* qpos, int nq, StereoFrame* out);
  /// As above and sets out->stamp = stamp [s].
  bool Render(const double* qpos, int nq, double stamp, StereoFrame* out);

  /// Whether Render fills left_depth (default true). Off, the depth buffer is not read back,
  /// which saves its transfer and conversion when only the images are used.
  void set_left_depth(bool on);
  /// Whether Render leaves out the geoms that lie wholly outside a camera's view volume
  /// (default true). The images are the same either way; off is for checking that.
  void set_frustum_culling(bool on);
  /// Why the last Render returned false.
  const std::string& error() const;
  /// "egl" or "osmesa".
  const char* backend() const;
  /// The visual model (e.g. for nq or for checking what it contains).
  const mjModel* model() const;

 private:
  struct Impl;
  explicit StereoRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace weaver::sim
