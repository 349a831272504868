#pragma once
/// Commands for looking at runs and for MuJoCo's own tools: `weaver view` (self-contained 3D
/// replay page of a run), `weaver mjcf` (the model as MJCF files), `weaver scenarios` and
/// `weaver --version`; and the chase-camera video and pictures rendered from a recording.
/// Bad input throws weaver::ConfigError (exit 2 in the caller); runtime failure returns 1.

#include <string>
#include <vector>

#include "weaver/experiments/aggregate.h"
#include "weaver/experiments/commands.h"
#include "weaver/experiments/recording.h"
#include "weaver/experiments/report.h"
#include "weaver/experiments/weaver_config.h"
#include "weaver/sim/chase_camera.h"
#include "weaver/sim/terrain.h"

namespace weaver::experiments {

/// Whether the viewer page was bundled into this binary (node was found at build time).
bool ViewerAvailable();
/// The viewer page with `recording` embedded (qpos left out): one HTML file that works
/// offline from file://. Throws std::runtime_error when the viewer was not built.
std::string BuildViewerHtml(const Recording& recording);
/// The page without a recording: it fetches /recording.json and /frames from its server (live).
std::string LiveViewerHtml();

struct ViewOptions {
  std::string run_dir;
  std::string out;  ///< "" : RUN_DIR/viewer.html
};
/// `weaver view RUN_DIR [--out FILE]`: reads RUN_DIR/recording.json, writes the page. A missing
/// or malformed recording is bad input (ConfigError naming the file and the key).
int ViewCommand(const ViewOptions& options);
/// Reads and parses RUN_DIR/recording.json, throwing ConfigError naming the file and key.
Recording LoadRecording(const std::string& run_dir);

struct MjcfOptions {
  std::string scenario = "testbed";
  std::string config_path;
  std::string out_dir = "out/mjcf";
};
/// `weaver mjcf --scenario S --out DIR`: DIR/weaver_<scenario>.xml plus the hfield file.
int MjcfCommand(const MjcfOptions& options);

/// `weaver scenarios`: one line per built-in course (name, length, segments).
int ScenariosCommand();

/// Version, build type, MuJoCo and OpenCV versions (several lines).
std::string VersionText();

/// Chase-camera images of a run, rendered from its recording with MuJoCo's offscreen renderer
/// in the visual model (grass included) rebuilt from the scenario and the configuration.
struct ChaseRendering {
  int width = 640;
  int height = 360;
};

/// Time constant of the chase camera's low-pass on the torso position [s]: the stride's sway
/// (about 1 Hz) does not shake the picture, the walk (0.1-0.5 m/s) stays in it.
inline constexpr double kChaseTimeConstant_s = 0.6;

/// One picture of the chase video: the recorded frame and the camera's view of it.
struct ChaseFrame {
  int frame = 0;  ///< index into the recording's frames
  sim::ChaseView view;
};
/// The frames the chase video shows (every `stride`-th, up to `max_seconds` of run time when
/// > 0), the camera following the body named torso (Recording::TorsoIndex) through a low-pass
/// of kChaseTimeConstant_s.
std::vector<ChaseFrame> ChaseFrames(const Recording& recording, int stride = 1,
                                    double max_seconds = 0.0);

/// The frame a segment's picture shows: the middle one of the frames with the torso over the
/// segment (x in [x_begin, x_end)), -1 if the torso never was.
int SegmentPictureFrame(const Recording& recording, const sim::SegmentInfo& segment);

/// Renders the frames of `recording` (at its frame rate) and pipes them to Debian's ffmpeg,
/// which encodes `path` (H.264 in MP4, or an animated GIF / WebP by the file's extension).
/// `max_seconds` > 0 stops after that much run time, `speed` plays faster. Returns "" or the
/// reason it failed (no GL context, no ffmpeg, ffmpeg's exit status).
std::string WriteChaseVideo(const Recording& recording, const WeaverConfig& config,
                            const std::string& scenario, const std::string& path,
                            const ChaseRendering& size, double max_seconds = 0.0,
                            double speed = 1.0);

/// A PNG picture per segment: the robot at SegmentPictureFrame (segments it never reached are
/// left out). Each entry is {segment name, PNG
/// bytes}. Returns an empty list and sets *error when no GL context can be made.
struct SegmentPicture {
  std::string segment;
  double t = 0.0;  ///< time of the frame [s]
  std::vector<unsigned char> png;
};
std::vector<SegmentPicture> RenderSegmentPictures(const Recording& recording,
                                                  const WeaverConfig& config,
                                                  const std::string& scenario,
                                                  const ChaseRendering& size, std::string* error);

/// For the experiment report: writes every run's viewer page (RUN_DIR/viewer.html) and links it,
/// renders a picture per segment from the first finished run (baseline mode first), and adds
/// the course profile. Runs without a recording are listed without a link. Never throws for a
/// missing GL context or a bad recording: the report says what is missing instead.
void AddRunMediaToReport(const std::string& experiment_dir, const std::vector<RunRecord>& records,
                         const std::string& baseline, const WeaverConfig& config,
                         const std::string& scenario, ReportInput* input);

/// What `weaver run` can show besides its files.
struct RunMediaOptions {
  std::string video_path;       ///< --video FILE: chase-camera video rendered after the run
  int view_port = 0;            ///< --view [PORT]: live viewer on 127.0.0.1:PORT (0: off)
  double video_speed = 1.0;     ///< --video-speed: play this many times faster (every n-th frame)
  double view_linger_s = -1.0;  ///< after the run, keep serving this long (< 0: until Ctrl-C)
};
/// `weaver run` with --video / --view: RunCommand, then the video from the run's recording.
int RunWithMedia(const RunOptions& run, const RunMediaOptions& media);

}  // namespace weaver::experiments
