#include "weaver/experiments/view_command.h"

#include <gtest/gtest.h>

namespace weaver::experiments {
namespace {

/// A testbed-like recording: a loose stone's body (and free joint) first, at rest at x = 5 m,
/// then the torso walking from x = 0.5 m at 0.3 m/s; 3 s at 30 Hz. qpos[0..2] is the stone's.
Recording StoneFirstRecording() {
  Recording r;
  r.frame_rate = 30.0;
  r.model.bodies = {{"stone_0", -1}, {"torso", -1}};
  r.model.nq = 14;
  for (int k = 0; k < 90; ++k) {
    const float t = static_cast<float>(k) / 30.0f;
    const float x = 0.5f + 0.3f * t;
    r.t.push_back(t);
    r.body_poses.insert(r.body_poses.end(),
                        {5.0f, 0.2f, 0.05f, 1, 0, 0, 0, x, 0.0f, 0.25f, 1, 0, 0, 0});
    r.qpos.insert(r.qpos.end(), {5.0f, 0.2f, 0.05f, 1, 0, 0, 0, x, 0.0f, 0.25f, 1, 0, 0, 0});
  }
  r.terrain.segments = {{"A", "flat", 0.0, 1.0, 0.0, 0.0, 0.6, false},
                        {"B", "rough", 1.0, 2.0, 0.05, 0.01, 0.9, false},
                        {"C", "stones", 4.0, 6.0, 0.05, 0.01, 0.9, false}};
  return r;
}

// The chase camera once followed qpos[0..2], which on the testbed is stone_0's free joint: the
// video showed a stone lying on the course (issue 15).
TEST(ChaseFramesTest, FollowTheTorsoNotTheFirstFreeJoint) {
  const Recording r = StoneFirstRecording();
  const std::vector<ChaseFrame> frames = ChaseFrames(r);
  ASSERT_EQ(frames.size(), 90u);
  // Starts on the torso; after 3 s it trails it by about speed * time constant (0.18 m).
  EXPECT_NEAR((frames.front().view.lookat_W - r.body_position(0, 1)).norm(), 0.0, 1e-6);
  const Vec3 end = r.body_position(89, 1);
  EXPECT_NEAR(frames.back().view.lookat_W.x(), end.x() - 0.3 * kChaseTimeConstant_s, 0.03);
  EXPECT_NEAR(frames.back().view.lookat_W.y(), 0.0, 1e-6);
  EXPECT_NEAR(frames.back().view.lookat_W.z(), 0.25, 1e-6);
}

TEST(ChaseFramesTest, StrideAndMaxSecondsPickTheFrames) {
  const std::vector<ChaseFrame> frames = ChaseFrames(StoneFirstRecording(), 3, 1.0);
  ASSERT_EQ(frames.size(), 11u);  // frames 0, 3, ..., 30 (t = 1.0 s)
  EXPECT_EQ(frames[1].frame, 3);
  EXPECT_EQ(frames.back().frame, 30);
}

TEST(ChaseFramesTest, SegmentPicturesAreTakenWhereTheTorsoIs) {
  const Recording r = StoneFirstRecording();
  // The torso crosses A from frame 0 to 49 (x < 1 m), the stone lies on C, the torso never does.
  EXPECT_EQ(SegmentPictureFrame(r, r.terrain.segments[0]), 25);
  EXPECT_GT(SegmentPictureFrame(r, r.terrain.segments[1]), 49);
  EXPECT_EQ(SegmentPictureFrame(r, r.terrain.segments[2]), -1);
}

}  // namespace
}  // namespace weaver::experiments
