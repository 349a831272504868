#include "weaver/experiments/recording.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "weaver/experiments/base64.h"

namespace weaver::experiments {
namespace {

// Heights are stored as u16 steps of (max - min) / 65535: half a step of 0.3 m relief [m].
constexpr double kHeightTol = 0.3 / 65535.0;
// Floats round-trip exactly; doubles stored as float lose below 1e-7 relative.
constexpr double kFloatRel = 1e-6;
// Quantised poses: half a step, plus the float rounding of the value read back (8 m: 0.5 um).
constexpr double kPositionTol = kPoseStep_m / 2 + 1e-6;
constexpr double kQuatTol = kQuatStep / 2 + 1e-7;

Recording MakeRecording() {
  Recording r;
  r.scenario = "unit";
  r.mode = "combined";
  r.seed = 7;
  r.notes = {"odometry: ground truth"};
  r.model.nq = 2;
  r.mass = 10.3;
  r.camera_width = 640;
  r.camera_height = 480;
  r.camera_far = 4.0;
  r.model.bodies = {{"torso", -1}, {"leg", 0}};
  sim::GeomDescription g;
  g.name = "LF_foot";
  g.body = 1;
  g.type = "sphere";
  g.size = {0.02, 0, 0};
  g.p_BG = {0.1, 0.2, 0.3};
  g.q_BG = {0.5, 0.5, 0.5, 0.5};
  g.rgba = {1, 0, 0, 1};
  r.model.geoms = {g};
  r.model.cameras = {{"stereo_left", 0, {0.2, 0.05, 0.1}, {1, 0, 0, 0}, 60.0}};
  r.terrain.name = "unit";
  r.terrain.width = 0.9;
  r.terrain.seed = 3;
  sim::Heightfield& hf = r.terrain.hfield;
  hf.rows = 3;
  hf.cols = 4;
  hf.x_min = -1.5;
  hf.y_min = -0.95;
  hf.spacing = 0.01;
  for (int i = 0; i < 12; ++i) hf.heights.push_back(0.3 * std::sin(i) - 0.05);
  r.terrain.segments = {{"A", "flat", 0.0, 1.0, 0.0, 0.0, 0.6, false},
                        {"B", "rough", 1.0, 2.0, 0.05, 0.01, 0.9, true}};
  r.terrain.grass = {{1.0, 2.0, 0.25, 400.0, 2.0}};
  r.terrain.waypoints = {Vec2(0, 0), Vec2(2, 0.1)};
  for (int k = 0; k < 5; ++k) {
    r.t.push_back(0.1f * static_cast<float>(k));
    for (int v = 0; v < 2 * kPoseFloats; ++v) r.body_poses.push_back(static_cast<float>(k + v));
    r.qpos.insert(r.qpos.end(), {static_cast<float>(k), -static_cast<float>(k)});
    r.p_est.insert(r.p_est.end(), {0.1f * static_cast<float>(k), 0.0f, 0.3f});
    r.contacts.push_back(static_cast<std::uint8_t>(0b101010 >> (k % 2)));
  }
  r.patches = {{0.2f, 1.0f, 0.0f, 0.1f, 0.3f, 0.2f, 0.4f, 0.6f}};
  r.signals = Timeseries({"t", "r_e", "c_virt"});
  r.signals.Append({0.0, 0.1, 1000.0});
  r.signals.Append({0.05, std::nan(""), 2500.5});
  return r;
}

/// A recording with physical poses: a stone that falls for three frames and then rests, the
/// torso walking 8 m along x while turning, and a leg swinging around it; 40 frames.
Recording MakeWalkingRecording() {
  Recording r = MakeRecording();
  r.model.bodies = {{"stone_0", -1}, {"torso", -1}, {"leg", 1}};
  r.t.clear();
  r.body_poses.clear();
  r.p_est.clear();
  r.contacts.clear();
  r.qpos.clear();
  r.model.nq = 0;
  for (int k = 0; k < 40; ++k) {
    const double t = k / 30.0;
    r.t.push_back(static_cast<float>(t));
    const double drop = std::max(0, 3 - k) * 0.004;
    const double yaw = 0.3 * std::sin(t);
    const std::vector<double> pose = {2.0,
                                      0.1,
                                      0.05 + drop,
                                      0.9,
                                      0.1,
                                      -0.3,
                                      std::sqrt(1 - 0.81 - 0.01 - 0.09),  // stone
                                      0.5 + 0.2 * k,
                                      -0.3 * t,
                                      0.25 + 0.01 * std::sin(9 * t),
                                      std::cos(yaw / 2),
                                      0,
                                      0,
                                      std::sin(yaw / 2),  // torso
                                      0.6 + 0.2 * k,
                                      0.1 * std::cos(5 * t),
                                      0.2,
                                      std::cos(t),
                                      std::sin(t),
                                      0,
                                      0};  // leg
    for (double v : pose) r.body_poses.push_back(static_cast<float>(v));
    r.p_est.insert(r.p_est.end(), {0.0f, 0.0f, 0.0f});
    r.contacts.push_back(0);
  }
  return r;
}

TEST(RecordingTest, TorsoIsFoundByName) {
  const Recording r = MakeWalkingRecording();
  EXPECT_EQ(r.TorsoIndex(), 1);
  EXPECT_NEAR(r.body_position(5, 1).x(), 1.5, 1e-6);
  EXPECT_EQ(MakeRecording().TorsoIndex(), 0);
  Recording unnamed = MakeRecording();
  unnamed.model.bodies[0].name = "base";
  EXPECT_EQ(unnamed.TorsoIndex(), 0);
}

TEST(RecordingTest, PosesAreQuantisedWithinHalfAStep) {
  const Recording in = MakeWalkingRecording();
  const std::string text = RecordingToJson(in);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["version"], 2);
  ASSERT_TRUE(j["frames"].contains("body_pose_q"));
  EXPECT_FALSE(j["frames"].contains("body_pose"));
  // Torso and leg move in all 39 later frames, the stone in the three it falls.
  EXPECT_EQ(j["frames"]["body_pose_q"]["moves"]["shape"], nlohmann::json({39 * 2 + 3, 7}));
  const Recording out = RecordingFromJson(text);
  ASSERT_EQ(out.body_poses.size(), in.body_poses.size());
  for (std::size_t i = 0; i < in.body_poses.size(); ++i) {
    const double tol = i % kPoseFloats < 3 ? kPositionTol : kQuatTol;
    EXPECT_NEAR(out.body_poses[i], in.body_poses[i], tol) << i;
  }
  // At rest is exactly at rest.
  for (int k = 4; k < 40; ++k) EXPECT_EQ(out.body_position(k, 0), out.body_position(3, 0));
  // 14 bytes a moving body a frame instead of 28: less than half the f32 block's base64.
  EXPECT_LT(j["frames"]["body_pose_q"].dump().size(), 40 * 3 * 28 * 4 / 3 / 2);
}

// A stone that fell off the course: in free fall it passes 32767 steps (1.64 m) a frame after
// 5 s and 107 km (int32 steps) after 148 s; the testbed's stone_12 does.
TEST(RecordingTest, LargeMovesAreJumps) {
  Recording in = MakeWalkingRecording();
  for (int k = 20; k < 40; ++k) {
    const double fall = 2.0 * (k - 19) + (k == 39 ? 2e6 : 0.0);
    in.body_poses[static_cast<std::size_t>(k) * 3 * kPoseFloats + 2] = static_cast<float>(-fall);
  }
  const std::string text = RecordingToJson(in);
  const nlohmann::json q = nlohmann::json::parse(text)["frames"]["body_pose_q"];
  ASSERT_EQ(q["jumps"].size(), 20u);
  EXPECT_EQ(q["jumps"][19][2], std::llround(-(40.0 + 2e6) / kPoseStep_m));
  const Recording out = RecordingFromJson(text);
  for (std::size_t i = 0; i < in.body_poses.size(); ++i) {
    // Far down, float32 itself rounds to 0.25 m.
    const double tol =
        i % kPoseFloats < 3 ? kPositionTol + std::abs(in.body_poses[i]) * 1e-7 : kQuatTol;
    EXPECT_NEAR(out.body_poses[i], in.body_poses[i], tol) << i;
  }
}

TEST(RecordingTest, PosesThatDoNotFitAreWrittenAsFloats) {
  // A pose that is not finite, a quaternion component beyond 1, a body 200 km away at the start.
  Recording nan = MakeWalkingRecording();
  nan.body_poses[7] = std::nanf("");
  Recording quat = MakeWalkingRecording();
  quat.body_poses[10] = 1.5f;
  Recording far = MakeWalkingRecording();
  far.body_poses[0] = 2e5f;
  for (const Recording& in : {nan, quat, far}) {
    const std::string text = RecordingToJson(in);
    EXPECT_TRUE(nlohmann::json::parse(text)["frames"].contains("body_pose"));
    const Recording out = RecordingFromJson(text);
    ASSERT_EQ(out.body_poses.size(), in.body_poses.size());
    for (std::size_t i = 0; i < in.body_poses.size(); ++i) {
      if (std::isnan(in.body_poses[i])) {
        EXPECT_TRUE(std::isnan(out.body_poses[i]));
      } else {
        EXPECT_EQ(out.body_poses[i], in.body_poses[i]) << i;
      }
    }
  }
}

TEST(RecordingTest, WholeNumberSignalsAreStoredAsIntegers) {
  Recording in = MakeRecording();
  in.signals = Timeseries({"stumbles", "segment", "f_stride", "x"});
  for (int i = 0; i < 400; ++i) {
    in.signals.Append({1000.0 + i, static_cast<double>(i / 60), 0.6, 0.5 + 0.001 * i});
  }
  const std::string text = RecordingToJson(in);
  const nlohmann::json columns = nlohmann::json::parse(text)["signals"]["columns"];
  EXPECT_EQ(columns["stumbles"]["dtype"], "u16");
  EXPECT_EQ(columns["stumbles"]["offset"], 1000.0);
  EXPECT_EQ(columns["segment"]["dtype"], "u8");
  EXPECT_FALSE(columns["segment"].contains("offset"));
  EXPECT_EQ(columns["f_stride"]["dtype"], "u8");  // constant: zeros above 0.6
  EXPECT_EQ(columns["x"]["dtype"], "f32");
  // Each reads back to the float it was.
  const Recording out = RecordingFromJson(text);
  for (const std::string& name : in.signals.names()) {
    for (std::size_t i = 0; i < 400; ++i) {
      EXPECT_EQ(out.signals.Column(name)[i],
                static_cast<double>(static_cast<float>(in.signals.Column(name)[i])))
          << name << " " << i;
    }
  }
}

// The version-1 file (every block f32) was written by the version-1 writer (commit b8d0227)
// from MakeRecording() with the poses below. Files of an old version do not change, so it has
// no regeneration script; web/test/recording.test.mjs reads it too.
TEST(RecordingTest, ReadsVersion1) {
  std::ifstream file(std::string(WEAVER_SOURCE_DIR) + "/tests/data/recording_v1.json");
  std::stringstream text;
  text << file.rdbuf();
  ASSERT_FALSE(text.str().empty());
  EXPECT_EQ(nlohmann::json::parse(text.str())["version"], 1);
  const Recording r = RecordingFromJson(text.str());
  ASSERT_EQ(r.frames(), 5);
  ASSERT_EQ(r.bodies(), 2);
  for (int k = 0; k < 5; ++k) {
    const float a = 0.1f * static_cast<float>(k);
    const std::vector<float> want = {0.5f + 0.01f * static_cast<float>(k),
                                     0.0f,
                                     0.3f,
                                     std::cos(a),
                                     0.0f,
                                     0.0f,
                                     std::sin(a),
                                     0.6f,
                                     0.1f,
                                     0.05f,
                                     1.0f,
                                     0.0f,
                                     0.0f,
                                     0.0f};
    const auto at = r.body_poses.begin() + k * 2 * kPoseFloats;
    EXPECT_EQ(std::vector<float>(at, at + 2 * kPoseFloats), want) << k;
  }
  EXPECT_EQ(r.qpos, MakeRecording().qpos);
  EXPECT_EQ(r.contacts, MakeRecording().contacts);
  EXPECT_EQ(r.signals.Column("c_virt")[1], static_cast<double>(2500.5f));
  EXPECT_EQ(r.model.geoms[0].name, "LF_foot");
}

TEST(RecordingTest, BadQuantisedPosesNameTheKey) {
  const nlohmann::json good = nlohmann::json::parse(RecordingToJson(MakeWalkingRecording()));
  std::string error;
  nlohmann::json doc = good;
  doc["frames"]["body_pose_q"]["p_step"] = -1;
  try {
    RecordingFromJson(doc.dump());
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("key 'frames.body_pose_q.p_step' is not a positive number (-1)"),
            std::string::npos)
      << error;
  // One more moved bit than rows of moves (frame 39, the stone).
  doc = good;
  auto moved = DecodeBase64(doc["frames"]["body_pose_q"]["moved"]["b64"]);
  moved.back() |= 1;
  doc["frames"]["body_pose_q"]["moved"]["b64"] = EncodeBase64(moved.data(), moved.size());
  error.clear();
  try {
    RecordingFromJson(doc.dump());
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("'frames.body_pose_q.moves' holds 81 rows, fewer than the bits set"),
            std::string::npos)
      << error;
  // A jump in moves without its row in jumps, and a row that is not three integers.
  doc = good;
  auto moves = DecodeBase64(doc["frames"]["body_pose_q"]["moves"]["b64"]);
  moves[0] = 0x00;
  moves[1] = 0x80;  // int16 -32768, little-endian
  doc["frames"]["body_pose_q"]["moves"]["b64"] = EncodeBase64(moves.data(), moves.size());
  error.clear();
  try {
    RecordingFromJson(doc.dump());
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("'frames.body_pose_q.jumps' row 0 is not 3 integer steps within 2^53 "
                       "(missing)"),
            std::string::npos)
      << error;
  doc["frames"]["body_pose_q"]["jumps"] = {{1, 2.5, 3}};
  error.clear();
  try {
    RecordingFromJson(doc.dump());
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("row 0 is not 3 integer steps within 2^53 ([1,2.5,3])"), std::string::npos)
      << error;
}

// Found by the recording fuzzer (issue 14 item 5, tests/fuzz/regressions/recording): a number
// beyond double escaped as nlohmann's out_of_range instead of the promised runtime_error.
TEST(RecordingTest, NumberBeyondDoubleIsNotJson) {
  try {
    RecordingFromJson(R"({"format": "weaver-recording", "version": 1e4007})");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("recording: not JSON"), std::string::npos) << e.what();
  }
}

TEST(RecordingTest, RoundTripsEveryField) {
  const Recording in = MakeRecording();
  const Recording out = RecordingFromJson(RecordingToJson(in));
  EXPECT_EQ(out.scenario, "unit");
  EXPECT_EQ(out.mode, "combined");
  EXPECT_EQ(out.seed, 7);
  EXPECT_EQ(out.notes, in.notes);
  EXPECT_EQ(out.mass, 10.3);
  EXPECT_EQ(out.camera_width, 640);
  EXPECT_EQ(out.camera_height, 480);
  EXPECT_EQ(out.camera_far, 4.0);
  ASSERT_EQ(out.bodies(), 2);
  EXPECT_EQ(out.model.bodies[1].name, "leg");
  EXPECT_EQ(out.model.bodies[1].parent, 0);
  ASSERT_EQ(out.model.geoms.size(), 1u);
  EXPECT_EQ(out.model.geoms[0].name, "LF_foot");
  EXPECT_EQ(out.model.geoms[0].p_BG, in.model.geoms[0].p_BG);
  EXPECT_EQ(out.model.geoms[0].q_BG, in.model.geoms[0].q_BG);
  ASSERT_EQ(out.model.cameras.size(), 1u);
  EXPECT_EQ(out.model.cameras[0].fovy_deg, 60.0);
  EXPECT_EQ(out.t, in.t);
  EXPECT_EQ(out.body_poses, in.body_poses);
  EXPECT_EQ(out.qpos, in.qpos);
  EXPECT_EQ(out.p_est, in.p_est);
  EXPECT_EQ(out.contacts, in.contacts);
  ASSERT_EQ(out.patches.size(), 1u);
  EXPECT_EQ(out.patches[0].h_e, 0.6f);
  EXPECT_EQ(out.patches[0].half_width, 0.2f);
  // Terrain: grid exact, heights within half a quantisation step.
  const sim::Heightfield& h = out.terrain.hfield;
  EXPECT_EQ(h.rows, 3);
  EXPECT_EQ(h.cols, 4);
  EXPECT_EQ(h.x_min, -1.5);
  ASSERT_EQ(h.heights.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_NEAR(h.heights[i], in.terrain.hfield.heights[i], kHeightTol) << i;
  }
  ASSERT_EQ(out.terrain.segments.size(), 2u);
  EXPECT_EQ(out.terrain.segments[1].type, "rough");
  EXPECT_TRUE(out.terrain.segments[1].has_grass);
  ASSERT_EQ(out.terrain.grass.size(), 1u);
  EXPECT_EQ(out.terrain.grass[0].density, 400.0);
  ASSERT_EQ(out.terrain.waypoints.size(), 2u);
  EXPECT_EQ(out.terrain.waypoints[1], Vec2(2, 0.1));
  // Signals as float, NaN kept.
  ASSERT_EQ(out.signals.rows(), 2u);
  EXPECT_NEAR(out.signals.Column("c_virt")[1], 2500.5, 2500.5 * kFloatRel);
  EXPECT_TRUE(std::isnan(out.signals.Column("r_e")[1]));
}

TEST(RecordingTest, QposCanBeLeftOut) {
  const Recording in = MakeRecording();
  const std::string with = RecordingToJson(in);
  const std::string without = RecordingToJson(in, {.include_qpos = false});
  EXPECT_LT(without.size(), with.size());
  EXPECT_TRUE(RecordingFromJson(without).qpos.empty());
}

TEST(RecordingTest, FlatTerrainStoresZeroSteps) {
  Recording in = MakeRecording();
  for (double& z : in.terrain.hfield.heights) z = 0.25;
  const Recording out = RecordingFromJson(RecordingToJson(in));
  for (double z : out.terrain.hfield.heights) EXPECT_EQ(z, 0.25);
}

TEST(RecordingTest, FrameAtFindsTheFrameAtOrBefore) {
  const Recording r = MakeRecording();
  EXPECT_EQ(r.FrameAt(-1.0), 0);
  EXPECT_EQ(r.FrameAt(0.0), 0);
  EXPECT_EQ(r.FrameAt(0.15), 1);
  EXPECT_EQ(r.FrameAt(0.2), 2);
  EXPECT_EQ(r.FrameAt(99.0), 4);
}

/// The message RecordingFromJson throws for `text`.
std::string ReadError(const std::string& text) {
  try {
    RecordingFromJson(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(RecordingTest, BadInputNamesTheKey) {
  nlohmann::json j = nlohmann::json::parse(RecordingToJson(MakeRecording()));
  EXPECT_NE(ReadError("{nope").find("not JSON"), std::string::npos);

  nlohmann::json v = j;
  v["version"] = 99;
  EXPECT_NE(ReadError(v.dump()).find("'version' value 99"), std::string::npos);

  nlohmann::json missing = j;
  missing["frames"].erase("p_est");
  EXPECT_NE(ReadError(missing.dump()).find("'frames.p_est'"), std::string::npos);

  nlohmann::json type = j;
  type["seed"] = "seven";
  EXPECT_NE(ReadError(type.dump()).find("'seed' has the wrong type"), std::string::npos);

  nlohmann::json count = j;
  count["frames"]["count"] = 6;
  EXPECT_NE(ReadError(count.dump()).find("block 'frames.t' holds 5 values, expected 6"),
            std::string::npos)
      << ReadError(count.dump());

  nlohmann::json dtype = j;
  dtype["frames"]["contacts"]["dtype"] = "f32";
  EXPECT_NE(ReadError(dtype.dump()).find("dtype 'f32', expected 'u8'"), std::string::npos);
}

// Found by the recording fuzzer: an integer key holding a float beyond int (1.8e21) was cast
// with undefined behaviour; a negative count or size wrapped to a huge one.
TEST(RecordingTest, IntegerKeysHoldIntegersThatFit) {
  const nlohmann::json good = nlohmann::json::parse(RecordingToJson(MakeRecording()));
  nlohmann::json doc = good;
  doc["seed"] = 1.8e21;
  EXPECT_NE(ReadError(doc.dump()).find("key 'seed' is not an integer in [-2147483648, 2147483647]"),
            std::string::npos);
  doc = good;
  doc["frames"]["count"] = -1;
  EXPECT_NE(ReadError(doc.dump()).find("key 'frames.count' is not an integer"), std::string::npos);
  doc = good;
  doc["model"]["nq"] = 2.5;
  EXPECT_NE(ReadError(doc.dump()).find("key 'model.nq' is not an integer"), std::string::npos);
  doc = good;
  doc["frames"]["t"]["shape"] = {-5.0};
  EXPECT_NE(ReadError(doc.dump()).find("key 'frames.t.shape' is not a list of sizes"),
            std::string::npos);
}

// Seen reading the reader for its fuzzer, reproduced with the harness (inputs in
// tests/fuzz/regressions/recording): a patch count of 2^61 + 1 times 8 values wrapped to the 8
// values present and the reader read past them (ASan: heap-buffer-overflow); a signal count
// with no columns appended rows without end; a waypoint that is not a pair threw nlohmann's
// type_error.
TEST(RecordingTest, CountsAndWaypointsAreChecked) {
  const nlohmann::json good = nlohmann::json::parse(RecordingToJson(MakeRecording()));
  nlohmann::json doc = good;
  doc["patches"]["count"] = (std::uint64_t{1} << 61) + 1;
  EXPECT_NE(ReadError(doc.dump()).find("block 'patches.data' holds 8 values, not 8 for each of"),
            std::string::npos);
  doc = good;
  doc["signals"]["names"] = nlohmann::json::array();
  doc["signals"]["count"] = 1000000000000;
  EXPECT_NE(ReadError(doc.dump())
                .find("key 'signals.count' is 1000000000000 but 'signals.names' is empty"),
            std::string::npos);
  doc = good;
  doc["terrain"]["waypoints"] = {5, {0, 1}};
  EXPECT_NE(ReadError(doc.dump()).find("'terrain.waypoints[]' needs [x, y], got 5"),
            std::string::npos);
}

}  // namespace
}  // namespace weaver::experiments
