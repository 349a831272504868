#pragma once
/// What a recording of a run needs from a MuJoCo model, read without MuJoCo headers outside sim:
/// the body tree, every drawable geom with its shape and pose in its body, the cameras, and the
/// poses of all bodies in W at one instant. The viewer rebuilds the robot from this description,
/// so what it draws is the same model the physics ran (not a second, hand-written one).

#include <array>
#include <string>
#include <vector>

#include "weaver/sim/mujoco_fwd.h"

namespace weaver::sim {

/// One body of the model (the world body excluded).
struct BodyDescription {
  std::string name;
  int parent = -1;  ///< index into ModelDescription::bodies, -1 for the world
};

/// One geom as the viewer draws it. Shapes follow MuJoCo's `size` conventions: box half sizes,
/// sphere radius, capsule / cylinder radius and half length along z of G, ellipsoid radii.
struct GeomDescription {
  std::string name;  ///< may be empty
  int body = -1;     ///< index into ModelDescription::bodies
  std::string type;  ///< "box" | "sphere" | "capsule" | "cylinder" | "ellipsoid"
  std::array<double, 3> size{};
  std::array<double, 3> p_BG{};            ///< geom origin in its body frame [m]
  std::array<double, 4> q_BG{1, 0, 0, 0};  ///< geom orientation in its body (w, x, y, z)
  std::array<double, 4> rgba{0.5, 0.5, 0.5, 1.0};
};

/// One camera fixed to a body (MuJoCo convention: looks along -z of the camera, y up).
struct CameraDescription {
  std::string name;
  int body = -1;  ///< index into ModelDescription::bodies
  std::array<double, 3> p_BC{};
  std::array<double, 4> q_BC{1, 0, 0, 0};  ///< (w, x, y, z)
  double fovy_deg = 45.0;                  ///< vertical field of view [deg]
};

/// The drawable part of a model.
struct ModelDescription {
  std::vector<BodyDescription> bodies;
  std::vector<GeomDescription> geoms;  ///< geoms of the bodies (world geoms such as the
                                       ///< terrain hfield are not included)
  std::vector<CameraDescription> cameras;
  int nq = 0;  ///< generalised positions (free joint + hinges)
};

/// Reads bodies 1..nbody-1, their box / sphere / capsule / cylinder / ellipsoid geoms and all
/// cameras of `m`. Other geom types (planes, meshes, hfields) are skipped.
ModelDescription DescribeModel(const mjModel* m);

/// Poses in W of every body for given generalised positions. It runs mj_kinematics on its own
/// mjData, so the poses belong to exactly these qpos (the xpos of a stepped mjData lag one
/// physics step behind its qpos) and the world's data is left alone.
class BodyPoseSampler {
 public:
  /// `m` must outlive the sampler.
  explicit BodyPoseSampler(const mjModel* m);
  ~BodyPoseSampler();
  BodyPoseSampler(const BodyPoseSampler&) = delete;
  BodyPoseSampler& operator=(const BodyPoseSampler&) = delete;

  /// Appends 7 floats per body 1..nbody-1 (x, y, z [m], qw, qx, qy, qz) to *out. `qpos` has the
  /// model's nq values.
  void Append(const double* qpos, std::vector<float>* out);

 private:
  const mjModel* m_;
  mjData* d_;
};

/// Version of the MuJoCo library loaded at run time, e.g. "2.2.2".
std::string MujocoVersion();

}  // namespace weaver::sim
