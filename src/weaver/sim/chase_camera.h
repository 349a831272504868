#pragma once
/// A third-person camera that follows the robot, rendered offscreen with MuJoCo's renderer
/// (mjr_*) from the visual model (physics MJCF plus grass). Used for `weaver run --video` and
/// for the pictures of the experiment report; never inside the control loop.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "weaver/common/types.h"
#include "weaver/sim/mujoco_fwd.h"

namespace weaver::sim {

struct Terrain;

/// Where the chase camera looks from (MuJoCo free camera around a look-at point).
struct ChaseView {
  Vec3 lookat_W = Vec3::Zero();  ///< point looked at [m] (usually the body origin)
  double azimuth_deg = 225.0;    ///< heading of the camera around z_W [deg]; 225 = behind-left
  double elevation_deg = -25.0;  ///< below the horizon is negative [deg]
  double distance = 1.8;         ///< from the look-at point [m]
};

/// One RGB image, rows top first.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width*height*3
};

/// Renders the visual model from a ChaseView into an offscreen buffer.
class ChaseRenderer {
 public:
  /// Loads `visual_mjcf`, fills its terrain from `terrain` (FillVisualTerrain), makes a GL
  /// context and an offscreen buffer of width x height [px] with shadows and the skybox (if the
  /// model has one) on: pictures, not sensing. Returns nullptr and sets *error when the model does
  /// not load, its terrain does not fit `terrain` or no GL context can be made.
  static std::unique_ptr<ChaseRenderer> Create(const std::string& visual_mjcf,
                                               const Terrain& terrain, int width, int height,
                                               std::string* error);
  ~ChaseRenderer();
  ChaseRenderer(const ChaseRenderer&) = delete;
  ChaseRenderer& operator=(const ChaseRenderer&) = delete;

  /// Poses the model with generalised positions `qpos` (nq must match), runs kinematics and
  /// renders the view into *out. False on a size mismatch (see error()).
  bool Render(const double* qpos, int nq, const ChaseView& view, RgbImage* out);

  const std::string& error() const;
  int nq() const;
  const char* backend() const;

 private:
  struct Impl;
  explicit ChaseRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace weaver::sim
