#include "weaver/sim/chase_camera.h"

#include <mujoco/mujoco.h>

#include <cstdlib>
#include <cstring>

#include "weaver/sim/gl_context.h"
#include "weaver/sim/grass.h"
#include "weaver/sim/hfield.h"
#include "weaver/sim/mjcf.h"
#include "weaver/sim/terrain.h"

namespace weaver::sim {

struct ChaseRenderer::Impl {
  GlContext gl;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  mjvScene scn;
  mjvOption opt;
  mjrContext con;
  bool scene_made = false;
  bool context_made = false;
  int width = 0;
  int height = 0;
  std::string error;
  std::vector<std::uint8_t> flipped;

  ~Impl() {
    if (context_made) mjr_freeContext(&con);
    if (scene_made) mjv_freeScene(&scn);
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

ChaseRenderer::ChaseRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ChaseRenderer::~ChaseRenderer() = default;

std::unique_ptr<ChaseRenderer> ChaseRenderer::Create(const std::string& visual_mjcf,
                                                     const Terrain& terrain, int width, int height,
                                                     std::string* error) {
  if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    *error = "chase camera size " + std::to_string(width) + "x" + std::to_string(height) +
             " is outside [16, 4096]";
    return nullptr;
  }
  auto impl = std::make_unique<Impl>();
  impl->width = width;
  impl->height = height;
  impl->m = LoadMjcfString(visual_mjcf, error);
  if (!impl->m) return nullptr;
  mjModel* m = impl->m;
  // The heights must be in the model before mjr_makeContext uploads the hfield mesh.
  if (!FillVisualTerrain(terrain, m, error)) return nullptr;
  m->vis.global.offwidth = width;
  m->vis.global.offheight = height;
  m->vis.quality.offsamples = 4;
  impl->d = mj_makeData(m);

  const char* preference = std::getenv("WEAVER_GL");
  if (!impl->gl.Make(preference ? preference : "", width, height, error)) return nullptr;
  mjv_defaultOption(&impl->opt);
  impl->opt.geomgroup[kGrassGeomGroup] = 1;
  mjv_defaultScene(&impl->scn);
  mjv_makeScene(m, &impl->scn, m->ngeom + 200);
  impl->scene_made = true;
  impl->scn.flags[mjRND_SHADOW] = 1;
  impl->scn.flags[mjRND_REFLECTION] = 0;
  impl->scn.flags[mjRND_SKYBOX] = 1;
  mjr_defaultContext(&impl->con);
  mjr_makeContext(m, &impl->con, mjFONTSCALE_50);
  impl->context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &impl->con);
  if (impl->con.currentBuffer != mjFB_OFFSCREEN || impl->con.offWidth < width ||
      impl->con.offHeight < height) {
    *error =
        "offscreen framebuffer unavailable in the " + std::string(impl->gl.backend()) + " context";
    return nullptr;
  }
  return std::unique_ptr<ChaseRenderer>(new ChaseRenderer(std::move(impl)));
}

bool ChaseRenderer::Render(const double* qpos, int nq, const ChaseView& view, RgbImage* out) {
  Impl& s = *impl_;
  if (nq != s.m->nq) {
    s.error = "Render: nq " + std::to_string(nq) + " != visual model nq " + std::to_string(s.m->nq);
    return false;
  }
  std::memcpy(s.d->qpos, qpos, sizeof(double) * static_cast<std::size_t>(nq));
  mj_kinematics(s.m, s.d);
  mj_comPos(s.m, s.d);
  mj_camlight(s.m, s.d);
  if (!s.gl.MakeCurrent()) {
    s.error = std::string("Render: cannot make the ") + s.gl.backend() + " context current";
    return false;
  }
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam.lookat[i] = view.lookat_W[i];
  cam.azimuth = view.azimuth_deg;
  cam.elevation = view.elevation_deg;
  cam.distance = view.distance;
  mjv_updateScene(s.m, s.d, &s.opt, nullptr, &cam, mjCAT_ALL, &s.scn);
  const mjrRect viewport = {0, 0, s.width, s.height};
  mjr_render(viewport, &s.scn, &s.con);
  const auto w = static_cast<std::size_t>(s.width);
  const auto h = static_cast<std::size_t>(s.height);
  s.flipped.resize(w * h * 3);
  mjr_readPixels(s.flipped.data(), nullptr, viewport, &s.con);
  // GL rows run bottom-up; flip to the usual top-down order.
  out->width = s.width;
  out->height = s.height;
  out->rgb.resize(w * h * 3);
  for (std::size_t r = 0; r < h; ++r) {
    std::memcpy(out->rgb.data() + r * w * 3, s.flipped.data() + (h - 1 - r) * w * 3, w * 3);
  }
  return true;
}

const std::string& ChaseRenderer::error() const { return impl_->error; }
int ChaseRenderer::nq() const { return impl_->m->nq; }
const char* ChaseRenderer::backend() const { return impl_->gl.backend(); }

}  // namespace weaver::sim
