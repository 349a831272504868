#pragma once
/// The recording of a run (`RUN_DIR/recording.json`, format in docs/recording.md): the drawable
/// model, the course, and at a fixed frame rate the pose of every body, the generalised
/// positions, the estimated body position and the foot contacts; every exteroceptive patch as
/// it entered the terrain map; and the controller signals of timeseries.csv. Numeric arrays are
/// little-endian binary blocks in base64 inside one JSON document, so that the browser viewer
/// reads the very same file with JSON.parse and typed arrays.

#include <cstdint>
#include <string>
#include <vector>

#include "weaver/common/types.h"
#include "weaver/experiments/timeseries.h"
#include "weaver/sim/camera_config.h"
#include "weaver/sim/recording_source.h"
#include "weaver/sim/terrain.h"

namespace weaver::sim {
class World;
}
namespace weaver::perception {
struct ExteroceptiveResult;
}

namespace weaver::experiments {

/// Value of the "format" key and the version this code writes. Version 2 stores the body poses
/// quantised and the integer-valued signals as integers (docs/recording.md); the reader also
/// reads version 1 (every block f32).
inline constexpr const char* kRecordingFormat = "weaver-recording";
inline constexpr int kRecordingVersion = 2;
/// The oldest version RecordingFromJson reads.
inline constexpr int kRecordingOldestVersion = 1;
/// Body frames per second of the recordings `weaver run` writes [Hz].
inline constexpr double kRecordingFrameRate = 30.0;
/// How long a recording of `weaver run` keeps its full frame rate [s]: a longer run halves the
/// rate of the whole recording each time it fills this many frames (RateHalver), so memory and
/// file size stay bounded however long it walks (docs/recording.md "Long runs").
inline constexpr double kRecordingFullRateWindow_s = 600.0;
/// Values per body per frame in Recording::body_poses: x, y, z [m], qw, qx, qy, qz.
inline constexpr int kPoseFloats = 7;
/// Position step of the quantised body poses [m]: a stored position is within half a step
/// (25 um) of the simulated one, and a body may move 32767 steps (1.64 m) between two frames.
inline constexpr double kPoseStep_m = 5e-5;
/// Quaternion component step of the quantised body poses: components in [-1, 1] as int16.
inline constexpr double kQuatStep = 1.0 / 32767.0;

/// One exteroceptive patch as written into the terrain map (perception/terrain_map.h).
struct RecordedPatch {
  float t = 0;            ///< stamp of the stereo frame [s]
  float x = 0, y = 0;     ///< patch centre in W [m]
  float yaw = 0;          ///< heading of the patch's long axis in W [rad]
  float half_length = 0;  ///< [m]
  float half_width = 0;   ///< [m]
  float r_e = 0;          ///< roughness (12) [0, 1]
  float h_e = 0;          ///< step height parameter (13) [0, 1]
};

/// A whole recording in memory.
struct Recording {
  std::string scenario;
  std::string mode;
  int seed = 0;
  std::vector<std::string> notes;  ///< approximations, shown by the viewer
  sim::ModelDescription model;
  double mass = 0.0;       ///< robot mass [kg] (CoT (23) in the viewer)
  int camera_width = 320;  ///< stereo image size [px] (the frustum's aspect)
  int camera_height = 240;
  double camera_far = 5.0;             ///< far clip plane of the stereo camera [m] (frustum depth)
  sim::Terrain terrain;                ///< hfield, segments, grass, waypoints (the path), width
  double frame_rate = 30.0;            ///< body frames per second [Hz]
  std::vector<float> t;                ///< frame times [s]
  std::vector<float> body_poses;       ///< frames x bodies x kPoseFloats, bodies as in model
  std::vector<float> qpos;             ///< frames x model.nq (for the offscreen renderers)
  std::vector<float> p_est;            ///< frames x 3: navigation's body position estimate in W [m]
  std::vector<std::uint8_t> contacts;  ///< per frame, bit l set when foot of LegId l touches
  std::vector<RecordedPatch> patches;  ///< valid stereo patches in time order
  Timeseries signals;  ///< controller signals at the log rate (columns of timeseries.csv)

  int frames() const { return static_cast<int>(t.size()); }
  int bodies() const { return static_cast<int>(model.bodies.size()); }
  /// Index of the body named "torso" (frame B) in model.bodies, 0 if none is. Not always 0:
  /// courses with loose stones list the stones' bodies first (web/src/recording.js torsoIndex).
  int TorsoIndex() const;
  /// Position in W [m] of body `body` in frame `frame` (body_poses); both must be in range.
  Vec3 body_position(int frame, int body) const;
  /// Index of the last frame at or before time `time` [s] (0 if before the first).
  int FrameAt(double time) const;
};

/// What RecordingToJson leaves out.
struct RecordingJsonOptions {
  bool include_qpos = true;  ///< the browser does not need qpos (about 10 % of the size)
};

/// The JSON text of `recording` (docs/recording.md).
std::string RecordingToJson(const Recording& recording, const RecordingJsonOptions& options = {});
/// Parses JSON text written by RecordingToJson. Throws std::runtime_error naming the key when a
/// key is missing, has the wrong type, a block has the wrong size, or the version is unknown.
Recording RecordingFromJson(const std::string& text);

/// The rows of `recording` after the given counts, for the live viewer (docs/recording.md
/// "Live"): {done, frames: {from, count, t, body_pose, p_est, contacts}, patches: {count, data},
/// signals: {count, columns}}. Counts past the end give empty blocks.
std::string RecordingChunkJson(const Recording& recording, int from_frame, int from_patch,
                               int from_signal, bool done);

/// Fills a Recording while a run simulates: call Sample once per control tick.
class RunRecorder {
 public:
  /// Describes the world's model and copies the course and the camera's image size.
  /// `frame_rate` [Hz] in [1, 1000]. `max_frames`: 0 keeps every frame and patch; otherwise at
  /// most this many of each, the frame rate (Recording::frame_rate) and the share of patches
  /// kept halving whenever it is reached (RateHalver).
  RunRecorder(const sim::World& world, const sim::Terrain& terrain, const sim::CameraConfig& camera,
              double frame_rate, std::size_t max_frames = 0);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// Records a frame when world.time() reached the next frame time, and the stereo patch of
  /// `last_frame` when it is valid and new. `p_WB_est`: the body position navigation used [m].
  void Sample(const sim::World& world, const Vec3& p_WB_est,
              const perception::ExteroceptiveResult& last_frame);
  /// Run identity and approximations for the viewer.
  void SetRun(const std::string& scenario, const std::string& mode, int seed,
              const std::vector<std::string>& notes);
  /// Controller signals (copied at the end of the run).
  void SetSignals(const Timeseries& signals) { recording_.signals = signals; }

  const Recording& recording() const { return recording_; }

 private:
  void DropOddFrames();

  Recording recording_;
  sim::BodyPoseSampler poses_;
  RateHalver frames_;
  RateHalver patches_;
  double base_rate_ = 30.0;  ///< [Hz]
  double next_frame_ = 0.0;
  double last_patch_stamp_ = -1.0;
};

}  // namespace weaver::experiments
