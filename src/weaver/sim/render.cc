#include "weaver/sim/render.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdlib>
#include <cstring>

#include "weaver/sim/gl_context.h"
#include "weaver/sim/grass.h"
#include "weaver/sim/hfield.h"
#include "weaver/sim/mjcf.h"
#include "weaver/sim/terrain.h"

namespace weaver::sim {
namespace {

/// Loads the visual MJCF (sim/mjcf.h's loader) with this file's error wording.
mjModel* LoadVisualMjcf(const std::string& xml, std::string* error) {
  std::string why;
  mjModel* m = LoadMjcfString(xml, &why);
  if (!m) *error = "visual MJCF does not load: " + why;
  return m;
}

/// X_WC of a MuJoCo camera in the optical convention (x right, y down, z forward).
Pose3 OpticalPose(const mjData* d, int cam) {
  Mat3 R_WM;  // MuJoCo camera frame: x right, y up, looks along -z
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R_WM(i, j) = d->cam_xmat[9 * cam + 3 * i + j];
  }
  Pose3 X_WC = Pose3::Identity();
  X_WC.linear() = R_WM * Vec3(1.0, -1.0, -1.0).asDiagonal();
  X_WC.translation() =
      Vec3(d->cam_xpos[3 * cam], d->cam_xpos[3 * cam + 1], d->cam_xpos[3 * cam + 2]);
  return X_WC;
}

/// True if a sphere (centre p_W [m], radius r [m]) lies wholly outside the view volume of camera
/// `cam`: behind its near plane, past its far plane or beyond one side. Conservative (a sphere
/// near a corner may be kept), so dropping such geoms leaves the image as it was.
bool OutsideFrustum(const mjModel* m, const mjData* d, int cam, double aspect, const float* p_W,
                    double r) {
  const mjtNum* R_WM = d->cam_xmat + 9 * cam;  // MuJoCo camera: x right, y up, looks along -z
  const mjtNum* p_WM = d->cam_xpos + 3 * cam;
  double p_M[3] = {0.0, 0.0, 0.0};
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) p_M[j] += R_WM[3 * i + j] * (p_W[i] - p_WM[i]);
  }
  const double depth = -p_M[2];
  const double extent = m->stat.extent;
  if (depth < m->vis.map.znear * extent - r || depth > m->vis.map.zfar * extent + r) return true;
  // Side planes through the optical centre; distance to the plane |u| = t * depth is
  // (|u| - t * depth) / sqrt(1 + t^2).
  const double ty = std::tan(0.5 * m->cam_fovy[cam] * kPi / 180.0);
  const double tx = ty * aspect;
  return (std::abs(p_M[0]) - tx * depth) > r * std::sqrt(1.0 + tx * tx) ||
         (std::abs(p_M[1]) - ty * depth) > r * std::sqrt(1.0 + ty * ty);
}

/// True if a box (centre and axes those of geom `g`, local x in [-hx, hx], y in [-hy, hy], z in
/// [z_low, z_high] [m]) lies wholly outside one plane of the view volume of camera `cam`. Tighter
/// than a bounding sphere for flat, wide geoms such as the terrain tiles, whose far side the
/// camera's upper plane (10 deg below the horizon at the mount's pitch) cuts long before the far
/// plane.
bool BoxOutsideFrustum(const mjModel* m, const mjData* d, int cam, double aspect, const mjvGeom& g,
                       double hx, double hy, double z_low, double z_high) {
  const mjtNum* R_WM = d->cam_xmat + 9 * cam;
  const mjtNum* p_WM = d->cam_xpos + 3 * cam;
  const double extent = m->stat.extent;
  const double zn = m->vis.map.znear * extent;
  const double zf = m->vis.map.zfar * extent;
  const double ty = std::tan(0.5 * m->cam_fovy[cam] * kPi / 180.0);
  const double tx = ty * aspect;
  // Bit k set: every corner so far lies outside plane k (near, far, left, right, bottom, top).
  unsigned outside_all = 0x3f;
  for (int corner = 0; corner < 8; ++corner) {
    const double local[3] = {(corner & 1) ? hx : -hx, (corner & 2) ? hy : -hy,
                             (corner & 4) ? z_high : z_low};
    double p_W[3];
    for (int i = 0; i < 3; ++i) {
      p_W[i] = g.pos[i] + g.mat[3 * i] * local[0] + g.mat[3 * i + 1] * local[1] +
               g.mat[3 * i + 2] * local[2] - p_WM[i];
    }
    double p_M[3] = {0.0, 0.0, 0.0};  // MuJoCo camera: x right, y up, looks along -z
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) p_M[j] += R_WM[3 * i + j] * p_W[i];
    }
    const double depth = -p_M[2];
    const unsigned out = (depth < zn ? 1u : 0u) | (depth > zf ? 2u : 0u) |
                         (p_M[0] < -tx * depth ? 4u : 0u) | (p_M[0] > tx * depth ? 8u : 0u) |
                         (p_M[1] < -ty * depth ? 16u : 0u) | (p_M[1] > ty * depth ? 32u : 0u);
    outside_all &= out;
    if (outside_all == 0) return false;
  }
  return true;
}

}  // namespace

struct StereoRenderer::Impl {
  GlContext gl;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  mjvScene scn;
  mjvOption opt;
  mjrContext con;
  bool scene_made = false;
  bool context_made = false;
  bool left_depth = true;
  bool cull = true;
  int cam_left = -1;
  int cam_right = -1;
  CameraConfig camera;
  std::string error;
  std::vector<std::uint8_t> rgb_flipped;
  std::vector<float> depth_raw;
  std::vector<mjvGeom> all_geoms;  // the pose's geoms before culling, for both cameras

  /// True if camera `cam` cannot see geom `g`: a heightfield (MuJoCo 2.2.2 leaves its
  /// geom_rbound 0) by its box (radius_x, radius_y, from -base to elevation), any other geom with
  /// a bounding sphere by the sphere. Geoms without either (planes, decoration) are kept.
  bool OutOfView(int cam, double aspect, const mjvGeom& g) const {
    if (g.objtype != mjOBJ_GEOM || g.objid < 0) return false;
    if (m->geom_type[g.objid] == mjGEOM_HFIELD && m->geom_dataid[g.objid] >= 0) {
      const mjtNum* size = m->hfield_size + 4 * m->geom_dataid[g.objid];
      return BoxOutsideFrustum(m, d, cam, aspect, g, size[0], size[1], -size[3], size[2]);
    }
    const double r = m->geom_rbound[g.objid];
    return r > 0 && OutsideFrustum(m, d, cam, aspect, g.pos, r);
  }

  ~Impl() {
    if (context_made) mjr_freeContext(&con);
    if (scene_made) mjv_freeScene(&scn);
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  /// Fills the scene's geoms from d for the current pose: once per stereo pair, as they do not
  /// depend on the camera. This is mjv_updateScene less its camera and lights (RenderCamera)
  /// and skins: the visual model has none, and MuJoCo 2.2.2 logs mjv_updateSkin as deprecated.
  void UpdateGeoms() {
    scn.ngeom = 0;
    mjv_addGeoms(m, d, &opt, nullptr, mjCAT_ALL, &scn);
    all_geoms.assign(scn.geoms, scn.geoms + scn.ngeom);
  }

  /// Puts into the scene the geoms of the pose that camera `cam` can see. MuJoCo draws every
  /// geom it is given; with shadows and reflections off, one outside the view volume adds no
  /// pixel, so only its cost goes (grass blades along the whole course, most behind the robot).
  /// Geoms without a bounding sphere (planes, decoration) are always kept; heightfields are
  /// tested by their box (OutOfView), so the terrain tiles out of view (hfield.h) go too.
  void SelectGeoms(int cam) {
    const double aspect = static_cast<double>(camera.width) / camera.height;
    scn.ngeom = 0;
    for (const mjvGeom& g : all_geoms) {
      if (cull && OutOfView(cam, aspect, g)) continue;
      scn.geoms[scn.ngeom++] = g;
    }
  }

  /// Renders camera `cam` and reads its RGB (and depth if `depth` is not null), top row first.
  /// The pose's geoms must be current (UpdateGeoms); the camera, its geoms and the lights are
  /// set here (the headlight follows the camera).
  void RenderCamera(int cam, std::vector<std::uint8_t>* rgb, std::vector<float>* depth) {
    mjvCamera view;
    mjv_defaultCamera(&view);
    view.type = mjCAMERA_FIXED;
    view.fixedcamid = cam;
    mjv_updateCamera(m, d, &view, &scn);
    mjv_makeLights(m, d, &scn);
    SelectGeoms(cam);
    const mjrRect viewport = {0, 0, camera.width, camera.height};
    mjr_render(viewport, &scn, &con);
    const auto w = static_cast<std::size_t>(camera.width);
    const auto h = static_cast<std::size_t>(camera.height);
    rgb_flipped.resize(w * h * 3);
    if (depth) depth_raw.resize(w * h);
    mjr_readPixels(rgb_flipped.data(), depth ? depth_raw.data() : nullptr, viewport, &con);
    // GL rows run bottom-up; flip to the usual top-down order.
    rgb->resize(w * h * 3);
    for (std::size_t r = 0; r < h; ++r) {
      std::memcpy(rgb->data() + r * w * 3, rgb_flipped.data() + (h - 1 - r) * w * 3, w * 3);
    }
    if (depth) ConvertDepth(depth);
  }

  /// depth_raw (GL's non-linear depth buffer, bottom-up) to metres along the optical axis.
  void ConvertDepth(std::vector<float>* depth) const {
    const auto w = static_cast<std::size_t>(camera.width);
    const auto h = static_cast<std::size_t>(camera.height);
    const double extent = m->stat.extent;
    const double zn = m->vis.map.znear * extent;
    const double zf = m->vis.map.zfar * extent;
    depth->resize(w * h);
    for (std::size_t r = 0; r < h; ++r) {
      const float* src = depth_raw.data() + (h - 1 - r) * w;
      float* dst = depth->data() + r * w;
      for (std::size_t c = 0; c < w; ++c) {
        dst[c] = static_cast<float>(zn / (1.0 - src[c] * (1.0 - zn / zf)));
      }
    }
  }
};

StereoRenderer::StereoRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StereoRenderer::~StereoRenderer() = default;

std::unique_ptr<StereoRenderer> StereoRenderer::Create(const std::string& visual_mjcf,
                                                       const CameraConfig& camera,
                                                       const Terrain* terrain, std::string* error) {
  auto impl = std::make_unique<Impl>();
  impl->camera = camera;
  impl->m = LoadVisualMjcf(visual_mjcf, error);
  if (!impl->m) return nullptr;
  mjModel* m = impl->m;
  impl->cam_left = mj_name2id(m, mjOBJ_CAMERA, kLeftCameraName);
  impl->cam_right = mj_name2id(m, mjOBJ_CAMERA, kRightCameraName);
  if (impl->cam_left < 0 || impl->cam_right < 0) {
    *error = std::string("visual MJCF lacks camera '") +
             (impl->cam_left < 0 ? kLeftCameraName : kRightCameraName) + "'";
    return nullptr;
  }
  // The heights must be in the model before mjr_makeContext uploads the hfield mesh.
  if (terrain && !FillVisualTerrain(*terrain, m, error)) return nullptr;
  const double fovy_deg = camera.fovy * 180.0 / kPi;
  m->cam_fovy[impl->cam_left] = fovy_deg;
  m->cam_fovy[impl->cam_right] = fovy_deg;
  m->vis.global.offwidth = camera.width;
  m->vis.global.offheight = camera.height;
  // No multisampling: faster in software GL, and depth stays a single surface per pixel.
  m->vis.quality.offsamples = 0;
  m->vis.map.znear = static_cast<float>(camera.near / m->stat.extent);
  m->vis.map.zfar = static_cast<float>(camera.far / m->stat.extent);
  impl->d = mj_makeData(m);

  const char* preference = std::getenv("WEAVER_GL");
  if (!impl->gl.Make(preference ? preference : "", camera.width, camera.height, error)) {
    return nullptr;
  }
  mjv_defaultOption(&impl->opt);
  impl->opt.geomgroup[kGrassGeomGroup] = 1;
  mjv_defaultScene(&impl->scn);
  mjv_makeScene(m, &impl->scn, m->ngeom + 200);
  impl->scene_made = true;
  impl->scn.flags[mjRND_SHADOW] = 0;
  impl->scn.flags[mjRND_REFLECTION] = 0;
  impl->scn.flags[mjRND_SKYBOX] = 0;
  mjr_defaultContext(&impl->con);
  mjr_makeContext(m, &impl->con, mjFONTSCALE_50);
  impl->context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &impl->con);
  if (impl->con.currentBuffer != mjFB_OFFSCREEN || impl->con.offWidth < camera.width ||
      impl->con.offHeight < camera.height) {
    *error =
        "offscreen framebuffer unavailable in the " + std::string(impl->gl.backend()) + " context";
    return nullptr;
  }
  return std::unique_ptr<StereoRenderer>(new StereoRenderer(std::move(impl)));
}

bool StereoRenderer::Render(const double* qpos, int nq, StereoFrame* out) {
  return Render(qpos, nq, 0.0, out);
}

bool StereoRenderer::Render(const double* qpos, int nq, double stamp, StereoFrame* out) {
  Impl& s = *impl_;
  if (nq != s.m->nq) {
    s.error = "Render: nq " + std::to_string(nq) + " != visual model nq " + std::to_string(s.m->nq);
    return false;
  }
  if (nq > 0) std::memcpy(s.d->qpos, qpos, sizeof(double) * static_cast<std::size_t>(nq));
  mj_kinematics(s.m, s.d);
  mj_comPos(s.m, s.d);
  mj_camlight(s.m, s.d);
  if (!s.gl.MakeCurrent()) {
    s.error = std::string("Render: cannot make the ") + s.gl.backend() + " context current";
    return false;
  }
  s.UpdateGeoms();
  s.RenderCamera(s.cam_left, &out->left_rgb, s.left_depth ? &out->left_depth : nullptr);
  s.RenderCamera(s.cam_right, &out->right_rgb, nullptr);
  out->width = s.camera.width;
  out->height = s.camera.height;
  out->stamp = stamp;
  out->intrinsics =
      model::IntrinsicsFromFovy(s.camera.width, s.camera.height, s.camera.fovy, s.camera.baseline);
  out->X_WC_left = OpticalPose(s.d, s.cam_left);
  out->X_WC_right = OpticalPose(s.d, s.cam_right);
  return true;
}

const std::string& StereoRenderer::error() const { return impl_->error; }
void StereoRenderer::set_left_depth(bool on) { impl_->left_depth = on; }
void StereoRenderer::set_frustum_culling(bool on) { impl_->cull = on; }
const char* StereoRenderer::backend() const { return impl_->gl.backend(); }
const mjModel* StereoRenderer::model() const { return impl_->m; }

}  // namespace weaver::sim
