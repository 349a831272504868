#include "weaver/sim/render.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "weaver/sim/grass.h"
#include "weaver/sim/hfield.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/terrain.h"

namespace weaver::sim {
namespace {

constexpr double kPitch = 0.7;      // camera pitch below horizontal [rad]
constexpr double kRigHeight = 0.5;  // camera height above flat ground [m]

const char* kFlatCourse = R"(
name: flat
width: 1.0
seed: 1
waypoints: [[0, 0], [4, 0]]
segments:
  - {name: A, type: flat, length: 4.0, surface: wood}
)";

const char* kGrassCourse = R"(
name: lawn
width: 1.0
seed: 1
waypoints: [[0, 0], [4, 0]]
segments:
  - {name: A, type: flat, length: 4.0, surface: soil,
     grass: {height: 0.25, density: 1000, drag: 1}}
)";

/// Visual MJCF: the terrain (one hfield, or in tiles as the simulator's visual model has it),
/// optional decoration, a free camera rig with the stereo pair and a free box standing on the
/// ground (to see which geoms it touches).
std::string VisualMjcf(const Terrain& t, const std::string& decoration, bool tiled = false) {
  const double s = std::sin(kPitch);
  const double c = std::cos(kPitch);
  char cams[512];
  // MuJoCo cameras look along -z with y up: x = -y_W (right), y = up tilted forward.
  std::snprintf(cams, sizeof(cams),
                "<camera name=\"stereo_left\" pos=\"0 0.05 0\" xyaxes=\"0 -1 0 %.6f 0 %.6f\"/>"
                "<camera name=\"stereo_right\" pos=\"0 -0.05 0\" xyaxes=\"0 -1 0 %.6f 0 %.6f\"/>",
                s, c, s, c);
  return "<mujoco><asset>" + (tiled ? TerrainTilesAssetMjcf(t) : HeightfieldAssetMjcf(t)) +
         "</asset><worldbody>" + "<light pos=\"0 0 5\" dir=\"0 0 -1\" directional=\"true\"/>" +
         (tiled ? TerrainTilesGeomMjcf(t)
                : HeightfieldGeomMjcf(t, "contype=\"1\" conaffinity=\"1\"")) +
         decoration +
         "<body name=\"rig\"><freejoint/>"
         "<inertial pos=\"0 0 0\" mass=\"0.1\" diaginertia=\"1e-4 1e-4 1e-4\"/>" +
         cams +
         "</body><body name=\"box\" pos=\"-1 0.3 0.049\"><freejoint/>"
         "<geom name=\"box\" type=\"box\" size=\"0.05 0.05 0.05\"/></body>"
         "</worldbody></mujoco>";
}

/// qpos of the visual model with the rig at (x, 0, kRigHeight) and the box at rest.
std::vector<double> Qpos(const mjModel* m, double x) {
  std::vector<double> q(m->qpos0, m->qpos0 + m->nq);
  q[0] = x;
  q[1] = 0.0;
  q[2] = kRigHeight;
  return q;
}

std::unique_ptr<StereoRenderer> MakeOrSkip(const std::string& xml, const CameraConfig& cam,
                                           const Terrain& t, std::string* why) {
  std::string error;
  auto r = StereoRenderer::Create(xml, cam, &t, &error);
  if (!r) *why = error;
  return r;
}

void SavePng(const std::string& path, const std::vector<std::uint8_t>& rgb, int w, int h) {
  cv::Mat img(h, w, CV_8UC3, const_cast<std::uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_RGB2BGR);
  cv::imwrite(path, bgr);
}

/// Analytic depth along the optical axis of pixel (u, v) looking at the plane z = 0.
double PlaneDepth(const StereoFrame& f, const Heightfield& hf, int u, int v) {
  const CameraIntrinsics& k = f.intrinsics;
  const Vec3 d_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
  const Vec3 d_W = f.X_WC_left.linear() * d_C;
  if (d_W.z() >= 0.0) return INFINITY;
  const double t = -f.X_WC_left.translation().z() / d_W.z();
  // Only points on the heightfield count; past its edges the camera sees the background.
  const Vec3 p_W = f.X_WC_left.translation() + t * d_W;
  const double edge = 0.05;
  if (p_W.x() < hf.x_min + edge || p_W.x() > hf.x_min + (hf.cols - 1) * hf.spacing - edge ||
      p_W.y() < hf.y_min + edge || p_W.y() > hf.y_min + (hf.rows - 1) * hf.spacing - edge) {
    return INFINITY;
  }
  return t;
}

TEST(Render, IntrinsicsFromFovy) {
  const CameraIntrinsics k = model::IntrinsicsFromFovy(320, 240, kPi / 3, 0.1);
  EXPECT_NEAR(k.fy, 120.0 / std::tan(kPi / 6), 1e-9);
  EXPECT_EQ(k.fx, k.fy);
  EXPECT_EQ(k.cx, 159.5);
  EXPECT_EQ(k.cy, 119.5);
}

TEST(Render, MissingCameraIsAnError) {
  std::string error;
  EXPECT_EQ(StereoRenderer::Create("<mujoco/>", CameraConfig{}, nullptr, &error), nullptr);
  EXPECT_NE(error.find("stereo_left"), std::string::npos) << error;
  EXPECT_EQ(StereoRenderer::Create("<mujoco><bad", CameraConfig{}, nullptr, &error), nullptr);
  EXPECT_NE(error.find("does not load"), std::string::npos) << error;
}

TEST(Render, FlatGroundDepthMatchesPlane) {
  const Terrain t = BuildTerrain(ParseScenario(kFlatCourse, "flat"));
  const CameraConfig cam;  // 320 x 240, 60 deg
  std::string why;
  auto r = MakeOrSkip(VisualMjcf(t, ""), cam, t, &why);
  if (!r && why.rfind("no headless OpenGL context", 0) == 0) GTEST_SKIP() << why;
  ASSERT_NE(r, nullptr) << why;
  StereoFrame f;
  const std::vector<double> q = Qpos(r->model(), 0.5);
  ASSERT_TRUE(r->Render(q.data(), static_cast<int>(q.size()), 1.25, &f)) << r->error();
  EXPECT_EQ(f.stamp, 1.25);
  ASSERT_EQ(f.left_depth.size(), 320u * 240u);
  EXPECT_NEAR(f.X_WC_left.translation().y(), 0.05, 1e-12);
  EXPECT_NEAR(f.X_WC_right.translation().y(), -0.05, 1e-12);
  // Optical z axis points forward and down at the mount pitch.
  // (MuJoCo stores the camera orientation in single precision.)
  EXPECT_NEAR(f.X_WC_left.linear().col(2).z(), -std::sin(kPitch), 1e-5);

  // A 24-bit depth buffer over [0.05, 5] m resolves ~1e-5 m at 1 m; 0.2% covers rasterisation.
  constexpr double kRelDepthTol = 2e-3;
  int checked = 0;
  double worst = 0.0;
  for (int v = 0; v < f.height; v += 3) {
    for (int u = 0; u < f.width; u += 3) {
      const double truth = PlaneDepth(f, t.hfield, u, v);
      if (!(truth < 0.95 * cam.far)) continue;
      const double rel = std::abs(f.left_depth[v * f.width + u] - truth) / truth;
      worst = std::max(worst, rel);
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_LT(worst, kRelDepthTol);
  SavePng("/tmp/weaver_render_left.png", f.left_rgb, f.width, f.height);
  SavePng("/tmp/weaver_render_right.png", f.right_rgb, f.width, f.height);

  // Time per stereo pair (reported, never asserted).
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kFrames = 3;
  for (int i = 0; i < kFrames; ++i) r->Render(q.data(), static_cast<int>(q.size()), &f);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      kFrames;
  std::printf("[ render ] %s: %.1f ms per 320x240 stereo pair (RGB x2 + depth)\n", r->backend(),
              ms);

  // The random-dot ground gives stereo matching enough texture.
  cv::Mat left, right;
  cv::cvtColor(cv::Mat(f.height, f.width, CV_8UC3, f.left_rgb.data()), left, cv::COLOR_RGB2GRAY);
  cv::cvtColor(cv::Mat(f.height, f.width, CV_8UC3, f.right_rgb.data()), right, cv::COLOR_RGB2GRAY);
  constexpr int kDisparities = 96;
  constexpr int kBlock = 5;
  auto sgbm =
      cv::StereoSGBM::create(0, kDisparities, kBlock, 8 * kBlock * kBlock, 32 * kBlock * kBlock, 1,
                             0, 10, 100, 2, cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat disp;
  sgbm->compute(left, right, disp);
  int good = 0;
  int total = 0;
  for (int v = 0; v < f.height; ++v) {
    for (int u = kDisparities; u < f.width; ++u) {
      const double truth = f.left_depth[v * f.width + u];
      if (truth > 0.95 * cam.far) continue;
      ++total;
      const double d = disp.at<short>(v, u) / 16.0;
      if (d > 0.0 && std::abs(f.intrinsics.fx * cam.baseline / d - truth) < 0.05 * truth) ++good;
    }
  }
  const double fraction = static_cast<double>(good) / std::max(total, 1);
  std::printf("[ render ] SGBM valid within 5%%: %.1f%% of %d pixels\n", 100.0 * fraction, total);
  EXPECT_GT(fraction, 0.6);
}

TEST(Render, GrassIsSeenButNotTouched) {
  const Terrain t = BuildTerrain(ParseScenario(kGrassCourse, "lawn"));
  const std::string grass = GrassMjcf(t);
  ASSERT_FALSE(grass.empty());
  const CameraConfig cam;
  std::string why;
  auto r = MakeOrSkip(VisualMjcf(t, grass), cam, t, &why);
  if (!r && why.rfind("no headless OpenGL context", 0) == 0) GTEST_SKIP() << why;
  ASSERT_NE(r, nullptr) << why;
  StereoFrame f;
  const std::vector<double> q = Qpos(r->model(), 1.0);
  ASSERT_TRUE(r->Render(q.data(), static_cast<int>(q.size()), &f)) << r->error();
  SavePng("/tmp/weaver_render_grass_left.png", f.left_rgb, f.width, f.height);
  // Green pixels: the ground texture is brown and white, the blades green.
  int green = 0;
  for (std::size_t i = 0; i < f.left_rgb.size(); i += 3) {
    if (f.left_rgb[i + 1] > f.left_rgb[i] + 10 && f.left_rgb[i + 1] > f.left_rgb[i + 2] + 20) {
      ++green;
    }
  }
  const double green_fraction = static_cast<double>(green) / (f.width * f.height);
  std::printf("[ render ] grass covers %.1f%% of the view\n", 100.0 * green_fraction);
  EXPECT_GT(green_fraction, 0.3);

  // Blades make no contacts: the box in the grass touches only the terrain.
  const mjModel* m = r->model();
  mjData* d = mj_makeData(m);
  mj_forward(m, d);
  const int terrain_geom = mj_name2id(m, mjOBJ_GEOM, kTerrainHfieldName);
  const int box_geom = mj_name2id(m, mjOBJ_GEOM, "box");
  EXPECT_GT(d->ncon, 0);
  for (int i = 0; i < d->ncon; ++i) {
    const int g1 = d->contact[i].geom1;
    const int g2 = d->contact[i].geom2;
    EXPECT_TRUE((g1 == terrain_geom && g2 == box_geom) || (g2 == terrain_geom && g1 == box_geom))
        << g1 << " " << g2;
  }
  mj_deleteData(d);
}

TEST(Render, CullingAndDepthOffKeepTheImages) {
  const Terrain t = BuildTerrain(ParseScenario(kGrassCourse, "lawn"));
  std::string why;
  auto r = MakeOrSkip(VisualMjcf(t, GrassMjcf(t)), CameraConfig{}, t, &why);
  if (!r && why.rfind("no headless OpenGL context", 0) == 0) GTEST_SKIP() << why;
  ASSERT_NE(r, nullptr) << why;
  const std::vector<double> q = Qpos(r->model(), 1.0);
  const int nq = static_cast<int>(q.size());
  StereoFrame all;
  r->set_frustum_culling(false);
  ASSERT_TRUE(r->Render(q.data(), nq, &all)) << r->error();
  StereoFrame culled;
  r->set_frustum_culling(true);
  r->set_left_depth(false);
  ASSERT_TRUE(r->Render(q.data(), nq, &culled)) << r->error();
  // Geoms outside the view volume add no pixel: the images are the same byte for byte.
  EXPECT_TRUE(all.left_rgb == culled.left_rgb);
  EXPECT_TRUE(all.right_rgb == culled.right_rgb);
  EXPECT_TRUE(culled.left_depth.empty());
}

/// Set by BackEndsAgree for the child processes it starts: where RenderOneBackEnd writes.
constexpr const char* kDumpEnv = "WEAVER_RENDER_TEST_DUMP";

// Not a check by itself: the child process of BackEndsAgree (one GL back end per process, see
// gl_context.h). Renders the grass scene and writes the back end's name and the left image.
TEST(RenderBackEnd, RenderOneBackEnd) {
  const char* path = std::getenv(kDumpEnv);
  if (!path) GTEST_SKIP() << "run by Render.BackEndsAgree";
  const Terrain t = BuildTerrain(ParseScenario(kGrassCourse, "lawn"));
  std::string why;
  auto r = MakeOrSkip(VisualMjcf(t, GrassMjcf(t)), CameraConfig{}, t, &why);
  if (!r) GTEST_SKIP() << why;
  StereoFrame f;
  const std::vector<double> q = Qpos(r->model(), 1.0);
  ASSERT_TRUE(r->Render(q.data(), static_cast<int>(q.size()), &f)) << r->error();
  std::ofstream out(path, std::ios::binary);
  out << r->backend() << '\n';
  out.write(reinterpret_cast<const char*>(f.left_rgb.data()),
            static_cast<std::streamsize>(f.left_rgb.size()));
}

/// Runs RenderOneBackEnd in a child process with WEAVER_GL=backend; the left image, or empty
/// if that back end is unavailable here.
std::vector<std::uint8_t> RenderInChild(const std::string& backend) {
  const std::string path = "/tmp/weaver_render_backend_" + backend + ".bin";
  std::remove(path.c_str());
  const std::string gl_env = "WEAVER_GL=" + backend;
  const std::string dump_env = std::string(kDumpEnv) + "=" + path;
  std::string filter = "--gtest_filter=RenderBackEnd.RenderOneBackEnd";
  std::string self = "/proc/self/exe";
  char* argv[] = {self.data(), filter.data(), nullptr};
  std::vector<char*> envp;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "WEAVER_GL=", 10) != 0) envp.push_back(*e);
  }
  envp.push_back(const_cast<char*>(gl_env.c_str()));
  envp.push_back(const_cast<char*>(dump_env.c_str()));
  envp.push_back(nullptr);
  // The child's own test report would only repeat what this test prints.
  posix_spawn_file_actions_t quiet;
  posix_spawn_file_actions_init(&quiet);
  posix_spawn_file_actions_addopen(&quiet, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, self.c_str(), &quiet, nullptr, argv, envp.data());
  posix_spawn_file_actions_destroy(&quiet);
  if (spawned != 0) return {};
  int status = 0;
  waitpid(pid, &status, 0);
  std::ifstream in(path, std::ios::binary);
  std::string name;
  if (!std::getline(in, name) || name != backend) return {};
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Render, BackEndsAgree) {
  const std::vector<std::uint8_t> egl = RenderInChild("egl");
  const std::vector<std::uint8_t> osmesa = RenderInChild("osmesa");
  std::printf("[ render ] back ends here: egl %s, osmesa %s\n", egl.empty() ? "no" : "yes",
              osmesa.empty() ? "no" : "yes");
  if (egl.empty() || osmesa.empty()) GTEST_SKIP() << "needs both EGL and OSMesa";
  ASSERT_EQ(egl.size(), osmesa.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < egl.size(); ++i) sum += std::abs(int{egl[i]} - int{osmesa[i]});
  const double mean = sum / static_cast<double>(egl.size());
  std::printf("[ render ] EGL vs OSMesa: mean |difference| %.3f gray levels\n", mean);
  // Both are Mesa's llvmpipe, so the images should match to rounding; 2 gray levels on average
  // still allows a different rasteriser build while catching a wrong context (black or garbage).
  constexpr double kMeanAbsTol = 2.0;
  EXPECT_LT(mean, kMeanAbsTol);
}

// The visual model's terrain in tiles (hfield.h) must look like the single hfield: same
// triangles, texture continued across the seams; only the tiles out of view are left out. Past
// the grid's end the tiles' ground continues where the single hfield shows the background, so
// only the pixels where the single hfield is drawn are compared (and the others counted).
TEST(Render, TiledTerrainLooksLikeOneHeightfield) {
  const char* kRoughCourse = R"(
name: rough
width: 0.9
seed: 4
waypoints: [[0, 0], [5, 0]]
segments:
  - {name: A, type: flat, length: 1.0, surface: wood}
  - {name: B, type: rough, length: 2.5, surface: soil, max_height: 0.12, feature_size: 0.2}
  - {name: C, type: slope, length: 1.5, surface: concrete, angle_deg: 15}
)";
  const Terrain t = BuildTerrain(ParseScenario(kRoughCourse, "rough"));
  ASSERT_GE(TerrainTiles(t.hfield).size(), 3u);
  std::string why;
  auto whole = MakeOrSkip(VisualMjcf(t, ""), CameraConfig{}, t, &why);
  if (!whole && why.rfind("no headless OpenGL context", 0) == 0) GTEST_SKIP() << why;
  ASSERT_NE(whole, nullptr) << why;
  auto tiled = MakeOrSkip(VisualMjcf(t, "", true), CameraConfig{}, t, &why);
  ASSERT_NE(tiled, nullptr) << why;
  // Rig positions along the course, seams in view (every 0.5 m about the grid's
  // centre), the last looking past the grid's end.
  for (double x : {-0.6, 0.4, 1.1, 2.3, 3.2, 4.6}) {
    StereoFrame a;
    StereoFrame b;
    const std::vector<double> qa = Qpos(whole->model(), x);
    const std::vector<double> qb = Qpos(tiled->model(), x);
    ASSERT_TRUE(whole->Render(qa.data(), static_cast<int>(qa.size()), &a)) << whole->error();
    ASSERT_TRUE(tiled->Render(qb.data(), static_cast<int>(qb.size()), &b)) << tiled->error();
    ASSERT_EQ(a.left_rgb.size(), b.left_rgb.size());
    double sum = 0.0;
    int differing = 0;
    int compared = 0;
    for (std::size_t px = 0; px < a.left_depth.size(); ++px) {
      if (a.left_depth[px] > 0.99f * CameraConfig{}.far) continue;  // background in a
      for (std::size_t ch = 3 * px; ch < 3 * px + 3; ++ch) {
        const int d = std::abs(int{a.left_rgb[ch]} - int{b.left_rgb[ch]});
        sum += d;
        if (d > 10) ++differing;
        ++compared;
      }
    }
    ASSERT_GT(compared, 0);
    const double mean = sum / compared;
    const double share = static_cast<double>(differing) / compared;
    std::printf(
        "[ render ] tiles at x = %.1f m: mean |difference| %.4f gray levels, %.4f %% of "
        "values off by more than 10, %.1f %% of the view compared\n",
        x, mean, 100.0 * share, 100.0 * compared / static_cast<double>(a.left_rgb.size()));
    if (share > 0.0) {
      SavePng("/tmp/weaver_tiles_whole.png", a.left_rgb, a.width, a.height);
      SavePng("/tmp/weaver_tiles_tiled.png", b.left_rgb, b.width, b.height);
    }
    // Only the rounding of the texture coordinates may differ; a tile a fraction of a period
    // off would misplace its dots.
    EXPECT_LT(mean, 0.05) << "x = " << x;
    EXPECT_LT(share, 1e-3) << "x = " << x;
  }
}

TEST(Render, OneBackEndPerProcess) {
  const Terrain t = BuildTerrain(ParseScenario(kFlatCourse, "flat"));
  std::string why;
  auto first = MakeOrSkip(VisualMjcf(t, ""), CameraConfig{}, t, &why);
  if (!first && why.rfind("no headless OpenGL context", 0) == 0) GTEST_SKIP() << why;
  ASSERT_NE(first, nullptr) << why;
  const std::string used = first->backend();
  const char* previous = std::getenv("WEAVER_GL");
  const std::string saved = previous ? previous : "";
  setenv("WEAVER_GL", used == "egl" ? "osmesa" : "egl", 1);
  auto second = MakeOrSkip(VisualMjcf(t, ""), CameraConfig{}, t, &why);
  if (saved.empty()) {
    unsetenv("WEAVER_GL");
  } else {
    setenv("WEAVER_GL", saved.c_str(), 1);
  }
  EXPECT_EQ(second, nullptr);
  EXPECT_NE(why.find("already renders with " + used), std::string::npos) << why;
  // The same back end again is fine, and both renderers keep working side by side.
  auto third = MakeOrSkip(VisualMjcf(t, ""), CameraConfig{}, t, &why);
  ASSERT_NE(third, nullptr) << why;
  StereoFrame a;
  StereoFrame b;
  const std::vector<double> q = Qpos(first->model(), 0.5);
  const int nq = static_cast<int>(q.size());
  ASSERT_TRUE(first->Render(q.data(), nq, &a)) << first->error();
  ASSERT_TRUE(third->Render(q.data(), nq, &b)) << third->error();
  ASSERT_TRUE(first->Render(q.data(), nq, &b)) << first->error();
  EXPECT_TRUE(a.left_rgb == b.left_rgb);
}

}  // namespace
}  // namespace weaver::sim
