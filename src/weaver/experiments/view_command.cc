#include "weaver/experiments/view_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core/version.hpp>
#include <sstream>

#include "weaver/common/config.h"
#include "weaver/experiments/live_view.h"
#include "weaver/experiments/text_file.h"
#include "weaver/model/robot_model.h"
#include "weaver/perception/image_io.h"
#include "weaver/sim/chase_camera.h"
#include "weaver/sim/mjcf.h"
#include "weaver/sim/mjcf_export.h"
#include "weaver/sim/recording_source.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/terrain.h"
#include "weaver/sim/world.h"

#ifndef WEAVER_VERSION
#define WEAVER_VERSION "unknown"
#endif
#ifndef WEAVER_BUILD_TYPE
#define WEAVER_BUILD_TYPE "unknown"
#endif

namespace weaver::experiments {

// The page template, generated at build time by web/build.mjs (web/viewer.cmake).
extern const char* const kViewerPageChunks[];
extern const std::size_t kViewerPageChunkCount;

namespace fs = std::filesystem;

namespace {

constexpr const char* kRecordingPlaceholder = "<!--WEAVER_RECORDING-->";

std::string PageTemplate() {
  std::string page;
  for (std::size_t i = 0; i < kViewerPageChunkCount; ++i) page += kViewerPageChunks[i];
  return page;
}

/// The visual model (with grass) of the course the recording was made on.
std::unique_ptr<sim::ChaseRenderer> MakeChaseRenderer(const Recording& recording,
                                                      const WeaverConfig& config,
                                                      const std::string& scenario,
                                                      const ChaseRendering& size,
                                                      sim::Terrain* terrain, std::string* error) {
  // The run's own terrain draw (summary.json "terrain"), which the recording carries.
  *terrain = sim::BuildTerrain(sim::LoadScenario(scenario), 0.01, recording.terrain.seed);
  const model::RobotModel model(config.stack.robot);
  std::string mjcf = sim::BuildWorldMjcf(model, config.sim, *terrain, config.camera, true);
  // A sky for pictures (the cameras' model has none: their renderer turns the skybox off).
  const std::size_t assets_end = mjcf.find("</asset>");
  if (assets_end != std::string::npos) {
    mjcf.insert(assets_end,
                "<texture name=\"chase_sky\" type=\"skybox\" builtin=\"gradient\" "
                "rgb1=\"0.55 0.7 0.9\" rgb2=\"0.95 0.97 1\" width=\"64\" height=\"64\"/>\n");
  }
  auto renderer = sim::ChaseRenderer::Create(mjcf, *terrain, size.width, size.height, error);
  if (renderer && renderer->nq() != recording.model.nq) {
    *error = "the recording has nq " + std::to_string(recording.model.nq) +
             " but the model of scenario '" + scenario + "' has " + std::to_string(renderer->nq());
    return nullptr;
  }
  if (renderer &&
      recording.qpos.size() != static_cast<std::size_t>(recording.frames()) * recording.model.nq) {
    *error = "the recording has no qpos block (needed for rendering)";
    return nullptr;
  }
  return renderer;
}

/// Follows a point (the torso) with a low-pass on the look-at point, so the stride's sway does
/// not shake the picture.
class ChaseFollower {
 public:
  /// `time_constant` [s] of the low-pass; 0 looks at the point itself.
  explicit ChaseFollower(double time_constant) : tau_(time_constant) {}
  /// The view after `dt` [s] more, the point at `p_W` [m].
  sim::ChaseView Next(const Vec3& p_W, double dt) {
    if (!started_) {
      lookat_ = p_W;
      started_ = true;
    }
    const double a = dt / (tau_ + dt);
    lookat_ += a * (p_W - lookat_);
    sim::ChaseView view;
    view.lookat_W = lookat_;
    view.azimuth_deg = 55.0;  // looking along +x and +y: from behind the robot, on its right
    view.elevation_deg = -28.0;
    view.distance = 1.5;
    return view;
  }

 private:
  double tau_;
  bool started_ = false;
  Vec3 lookat_ = Vec3::Zero();
};

}  // namespace

std::vector<ChaseFrame> ChaseFrames(const Recording& recording, int stride, double max_seconds) {
  std::vector<ChaseFrame> out;
  if (recording.frames() == 0) return out;
  // The torso, not qpos[0..2]: on courses with loose stones the first free joint is a stone's.
  const int torso = recording.TorsoIndex();
  const double dt = stride / recording.frame_rate;
  ChaseFollower follower(kChaseTimeConstant_s);
  for (int i = 0; i < recording.frames(); i += stride) {
    const double t = recording.t[static_cast<std::size_t>(i)];
    if (max_seconds > 0 && t - recording.t[0] > max_seconds) break;
    out.push_back({i, follower.Next(recording.body_position(i, torso), dt)});
  }
  return out;
}

bool ViewerAvailable() { return kViewerPageChunkCount > 0; }

std::string LiveViewerHtml() {
  if (!ViewerAvailable()) {
    throw std::runtime_error(
        "this weaver was built without the browser viewer (node/npm were missing at build time; "
        "run scripts/setup and rebuild)");
  }
  return PageTemplate();
}

std::string BuildViewerHtml(const Recording& recording) {
  std::string page = LiveViewerHtml();
  std::string json = RecordingToJson(recording, {.include_qpos = false});
  // Inside <script> the only sequence that could end the element early is "</"; JSON allows
  // "\/" for "/", and base64 / numbers never contain '<'.
  for (std::size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 3)) {
    json.replace(at, 2, "<\\/");
  }
  const std::size_t at = page.find(kRecordingPlaceholder);
  if (at == std::string::npos) throw std::logic_error("viewer page lacks the recording slot");
  page.replace(at, std::string(kRecordingPlaceholder).size(),
               "<script id=\"recording\" type=\"application/json\">" + json + "</script>");
  return page;
}

Recording LoadRecording(const std::string& run_dir) {
  const fs::path path = fs::path(run_dir) / "recording.json";
  if (!fs::exists(path)) {
    throw ConfigError(path.string(), {"no recording: file not found (written by `weaver run`)"});
  }
  try {
    return RecordingFromJson(ReadText(path));
  } catch (const std::runtime_error& e) {
    throw ConfigError(path.string(), {e.what()});
  }
}

int ViewCommand(const ViewOptions& o) {
  const Recording recording = LoadRecording(o.run_dir);
  const fs::path out = o.out.empty() ? fs::path(o.run_dir) / "viewer.html" : fs::path(o.out);
  const std::string page = BuildViewerHtml(recording);
  std::ofstream file(out, std::ios::binary);
  file << page;
  if (!file) throw std::runtime_error("cannot write " + out.string());
  std::fprintf(stderr, "wrote %s (%.2f MB, %d frames, %.1f s): open it in a browser\n",
               out.string().c_str(), static_cast<double>(page.size()) / 1e6, recording.frames(),
               recording.frames() ? recording.t.back() : 0.0);
  return 0;
}

int MjcfCommand(const MjcfOptions& o) {
  const WeaverConfig config = LoadWeaverConfig(o.config_path);
  const sim::Scenario scenario = sim::LoadScenario(o.scenario);
  const sim::Terrain terrain = sim::BuildTerrain(scenario);
  const model::RobotModel model(config.stack.robot);
  // The standing pose the simulator starts every run in, as a keyframe.
  const sim::World world(model, config.sim, terrain, config.camera, 1);
  const std::vector<double> stand(world.data_qpos(), world.data_qpos() + world.nq());
  const std::string name = "weaver_" + scenario.name + ".xml";
  sim::WriteMjcfExport(sim::ExportMjcf(model, config.sim, terrain, config.camera, stand), o.out_dir,
                       name);
  std::fprintf(stderr,
               "wrote %s/%s and %s/%s\nopen with MuJoCo's viewer: simulate %s/%s (keyframe "
               "'stand' is the start pose; the actuators are torque motors with no controller, "
               "so the robot sinks unless driven)\n",
               o.out_dir.c_str(), name.c_str(), o.out_dir.c_str(), sim::kHfieldFileName,
               o.out_dir.c_str(), name.c_str());
  return 0;
}

int ScenariosCommand() {
  for (const std::string& name : sim::BuiltinScenarioNames()) {
    const sim::Scenario s = sim::LoadScenario(name);
    std::string segments;
    for (const sim::SegmentSpec& seg : s.segments) {
      if (!segments.empty()) segments += " ";
      segments += seg.name + ":" + sim::SegmentTypeName(seg.type) + (seg.grass ? "+grass" : "");
    }
    std::printf("%-10s %5.2f m x %.2f m, %zu segments: %s\n", name.c_str(), s.length(), s.width,
                s.segments.size(), segments.c_str());
  }
  return 0;
}

std::string VersionText() {
  return std::string("weaver ") + WEAVER_VERSION + " (" + WEAVER_BUILD_TYPE + " build)\n" +
         "MuJoCo " + sim::MujocoVersion() + "\nOpenCV " + CV_VERSION + "\n" + "viewer " +
         (ViewerAvailable() ? "bundled" : "not built (node/npm missing at build)");
}

std::string WriteChaseVideo(const Recording& recording, const WeaverConfig& config,
                            const std::string& scenario, const std::string& path,
                            const ChaseRendering& size, double max_seconds, double speed) {
  if (recording.frames() < 2) return "the recording has fewer than 2 frames";
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) {
    return "ffmpeg not found (Debian package ffmpeg; scripts/setup installs it)";
  }
  std::string error;
  sim::Terrain terrain;
  auto renderer = MakeChaseRenderer(recording, config, scenario, size, &terrain, &error);
  if (!renderer) return error;
  const std::string ext = fs::path(path).extension().string();
  const double fps = recording.frame_rate;
  // Frames are taken every `stride` recorded frames when playing faster than real time.
  const int stride = std::max(1, static_cast<int>(std::lround(speed)));
  char input[160];
  std::snprintf(input, sizeof(input),
                "ffmpeg -y -loglevel error -f rawvideo -pix_fmt rgb24 -s %dx%d -r %.6g -i - ",
                size.width, size.height, fps);
  std::string encode;
  if (ext == ".gif") {
    encode =
        "-vf \"fps=8,scale=360:-1:flags=lanczos,split[a][b];[a]palettegen=max_colors=64[p];"
        "[b][p]paletteuse=dither=bayer\" -loop 0 ";
  } else if (ext == ".webp") {
    encode = "-vf \"fps=8,scale=360:-1\" -c:v libwebp -quality 40 -compression_level 6 -loop 0 ";
  } else {
    encode = "-c:v libx264 -preset veryfast -crf 24 -pix_fmt yuv420p -movflags +faststart ";
  }
  const std::string command = input + encode + "'" + path + "'";
  std::FILE* pipe = popen(command.c_str(), "w");
  if (!pipe) return "cannot start ffmpeg";
  std::vector<double> qpos(static_cast<std::size_t>(recording.model.nq));
  sim::RgbImage image;
  for (const ChaseFrame& frame : ChaseFrames(recording, stride, max_seconds)) {
    const float* q = recording.qpos.data() + static_cast<std::size_t>(frame.frame) * qpos.size();
    for (std::size_t k = 0; k < qpos.size(); ++k) qpos[k] = q[k];
    if (!renderer->Render(qpos.data(), recording.model.nq, frame.view, &image)) {
      pclose(pipe);
      return renderer->error();
    }
    if (std::fwrite(image.rgb.data(), 1, image.rgb.size(), pipe) != image.rgb.size()) {
      pclose(pipe);
      return "ffmpeg stopped reading frames";
    }
  }
  const int status = pclose(pipe);
  if (status != 0) return "ffmpeg failed (status " + std::to_string(status) + ") on " + path;
  return "";
}

int SegmentPictureFrame(const Recording& recording, const sim::SegmentInfo& segment) {
  // The torso's x, not qpos[0]: on courses with loose stones that is a stone's.
  const int torso = recording.TorsoIndex();
  std::vector<int> over;
  for (int i = 0; i < recording.frames(); ++i) {
    const double x = recording.body_position(i, torso).x();
    if (x >= segment.x_begin && x < segment.x_end) over.push_back(i);
  }
  return over.empty() ? -1 : over[over.size() / 2];
}

std::vector<SegmentPicture> RenderSegmentPictures(const Recording& recording,
                                                  const WeaverConfig& config,
                                                  const std::string& scenario,
                                                  const ChaseRendering& size, std::string* error) {
  std::vector<SegmentPicture> pictures;
  sim::Terrain terrain;
  auto renderer = MakeChaseRenderer(recording, config, scenario, size, &terrain, error);
  if (!renderer) return pictures;
  const auto nq = static_cast<std::size_t>(recording.model.nq);
  std::vector<double> qpos(nq);
  sim::RgbImage image;
  const fs::path tmp =
      fs::temp_directory_path() / ("weaver_picture_" + std::to_string(::getpid()) + ".png");
  const int torso = recording.TorsoIndex();
  for (const sim::SegmentInfo& seg : recording.terrain.segments) {
    const int i = SegmentPictureFrame(recording, seg);
    if (i < 0) continue;
    const float* q = recording.qpos.data() + static_cast<std::size_t>(i) * nq;
    for (std::size_t k = 0; k < nq; ++k) qpos[k] = q[k];
    ChaseFollower still(0.0);
    if (!renderer->Render(qpos.data(), recording.model.nq,
                          still.Next(recording.body_position(i, torso), 1.0), &image)) {
      *error = renderer->error();
      return pictures;
    }
    // perception's PNG writer works on files: encode through a temporary one.
    if (!perception::WriteRgbPng(tmp.string(), image.rgb.data(), image.width, image.height)) {
      *error = "cannot write " + tmp.string();
      return pictures;
    }
    const std::string bytes = ReadText(tmp);
    pictures.push_back({seg.name, recording.t[static_cast<std::size_t>(i)],
                        std::vector<unsigned char>(bytes.begin(), bytes.end())});
  }
  fs::remove(tmp);
  return pictures;
}

int RunWithMedia(const RunOptions& run_in, const RunMediaOptions& media) {
  RunOptions run = run_in;
  if (!media.video_path.empty() && run.out_dir.empty()) {
    throw ConfigError("command line",
                      {"--video: needs --out (the video is made from the recording)"});
  }
  std::unique_ptr<LiveViewServer> live;
  if (media.view_port != 0) {
    live = std::make_unique<LiveViewServer>(media.view_port);
    std::fprintf(stderr, "live view: open http://127.0.0.1:%d/ (this machine only)\n",
                 media.view_port);
    run.on_sample = [&live](const Recording& r, const Timeseries& s, bool done) {
      live->Publish(r, s, done);
    };
  }
  const int rc = RunCommand(run);
  if (live && rc < 128) {  // a run ended by Ctrl-C ends the viewer too
    std::fprintf(stderr, "live view: run over, %ld requests served; still serving on port %d %s\n",
                 live->requests(), media.view_port,
                 media.view_linger_s < 0 ? "until Ctrl-C" : "for --view-linger seconds");
    live->Linger(media.view_linger_s);
  }
  if (rc != 0 || media.video_path.empty()) return rc;
  const WeaverConfig config = LoadWeaverConfig(run.config_path);
  std::fprintf(stderr, "rendering the chase camera into %s ...\n", media.video_path.c_str());
  const std::string error = WriteChaseVideo(LoadRecording(run.out_dir), config, run.scenario,
                                            media.video_path, {}, 0.0, media.video_speed);
  if (!error.empty()) {
    std::fprintf(stderr, "weaver: error: video: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(stderr, "wrote %s\n", media.video_path.c_str());
  return 0;
}

void AddRunMediaToReport(const std::string& experiment_dir, const std::vector<RunRecord>& records,
                         const std::string& baseline, const WeaverConfig& config,
                         const std::string& scenario, ReportInput* input) {
  const fs::path root(experiment_dir);
  // Baseline runs first, so that the pictures come from the reference set when it finished.
  std::vector<const RunRecord*> order;
  for (const RunRecord& r : records) {
    if (r.mode == baseline) order.push_back(&r);
  }
  for (const RunRecord& r : records) {
    if (r.mode != baseline) order.push_back(&r);
  }
  const RunRecord* pictured = nullptr;
  for (const RunRecord* r : order) {
    const std::string label = r->mode + " seed " + std::to_string(r->seed);
    const std::string outcome = r->summary ? OutcomeName(r->summary->outcome) : "no results";
    if (!fs::exists(fs::path(r->dir) / "recording.json")) continue;
    try {
      const Recording recording = LoadRecording(r->dir);
      const fs::path page = fs::path(r->dir) / "viewer.html";
      std::ofstream(page, std::ios::binary) << BuildViewerHtml(recording);
      input->run_links.push_back({label, fs::relative(page, root).generic_string(), outcome});
      if (!pictured && r->summary && r->summary->finished()) {
        std::string error;
        for (SegmentPicture& p :
             RenderSegmentPictures(recording, config, scenario, {480, 270}, &error)) {
          char caption[160];
          std::snprintf(caption, sizeof(caption), "segment %s: %s at t = %.1f s", p.segment.c_str(),
                        label.c_str(), p.t);
          input->pictures.push_back({p.segment, caption, std::move(p.png)});
        }
        input->pictures_note =
            error.empty() ? "Rendered with MuJoCo's offscreen renderer from the recording of " +
                                label + " (chase camera, grass shown)."
                          : "No pictures: " + error;
        pictured = r;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "weaver: no viewer for %s: %s\n", r->dir.c_str(), e.what());
    }
  }
  if (!pictured) input->pictures_note = "No pictures: no finished run with a recording.";

  const sim::Terrain terrain = sim::BuildTerrain(sim::LoadScenario(scenario));
  const double half = 0.5 * terrain.width;
  for (double x = 0.0; x <= terrain.length() + 1e-9; x += 0.02) {
    double z_max = -1e9;
    for (double y = -half; y <= half + 1e-9; y += terrain.hfield.spacing) {
      z_max = std::max(z_max, terrain.hfield.HeightAt(x, y));
    }
    input->profile.x.push_back(x);
    input->profile.z_mid.push_back(terrain.hfield.HeightAt(x, 0.0));
    input->profile.z_max.push_back(z_max);
  }
}

}  // namespace weaver::experiments
