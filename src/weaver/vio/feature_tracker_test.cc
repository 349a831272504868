#include "weaver/vio/feature_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>
#include <vector>

#include "weaver/vio/synthetic_plane.h"

namespace weaver::vio {
namespace {

// The scene of every test: a seeded random-texture ground plane z_P = 0 seen by the default
// rig (320 x 240, fx = 207.85 px, 0.1 m baseline) from the simulator's camera mount, 0.30 m
// above it and pitched 0.7 rad down, so the view spans 0.3-1.5 m of ground and disparities of
// 14-75 px. Images are exact plane-induced homographies of the texture (3 x 3 supersampled).
//
// Tolerances: the front end refines every match by an affine patch alignment, which on a plane
// is exact up to the renderer's bilinear interpolation and 8-bit rounding; it measures 0.01 px
// (rms) on the disparities and 0.04-0.07 px (rms) on the tracks here, up to 0.1 px and 0.4 px.
// The tests ask for 0.25 px on each disparity (1.5 % of depth at the far end, a quarter of the
// 1 px the estimator budgets per pixel measurement) and 0.5 px on each track.
constexpr double kDisparityTolerance = 0.25;  // [px]
constexpr double kTrackTolerance = 0.5;       // [px]

struct Scene {
  StereoRig rig;
  PlaneTexture texture = MakePlaneTexture(7, Vec2(-0.3, -2.0), Vec2(2.8, 2.0), 0.002);

  struct Pair {
    cv::Mat left, right;
  };
  Pair Render(const Pose3& X_PC) const {
    Pair pair;
    RenderPlaneStereo(texture, rig, X_PC, 3, &pair.left, &pair.right);
    return pair;
  }
  double TrueDisparity(const Pose3& X_PC, const Vec2& uv) const {
    return rig.fx * rig.baseline / PlaneDepth(rig, X_PC, uv);
  }
};

const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

// Camera poses of a robot walking along x_P with a swaying body.
Pose3 StartPose() { return GroundCameraPose(Vec3(0.0, 0.0, 0.30), 0.0, 0.70); }
// 5 cm ahead (0.35 m/s at 7 Hz), turned and rolled a little.
Pose3 NextPose() { return GroundCameraPose(Vec3(0.05, 0.01, 0.302), 0.03, 0.71, 0.005); }

// R_CprevC: rotates a bearing of the camera at X_b into the camera at X_a.
Mat3 RotationPrior(const Pose3& X_a, const Pose3& X_b) {
  return X_a.linear().transpose() * X_b.linear();
}

Vec2 Apply(const Mat3& H, const Vec2& p) {
  const Vec3 q = H * Vec3(p.x(), p.y(), 1.0);
  return q.head<2>() / q.z();
}

bool InImage(const Vec2& p, const StereoRig& rig, double margin) {
  return p.x() >= margin && p.y() >= margin && p.x() <= rig.width - 1 - margin &&
         p.y() <= rig.height - 1 - margin;
}

std::map<std::uint64_t, Vec2> ById(const FrameFeatures& frame) {
  std::map<std::uint64_t, Vec2> out;
  for (const FeatureObservation& f : frame.features) out[f.id] = f.uv_left;
  return out;
}

TEST(FeatureTracker, DisparitiesMatchThePlaneDepth) {
  const Scene& scene = GetScene();
  const Pose3 X = StartPose();
  const Scene::Pair pair = scene.Render(X);
  FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});
  const FrameFeatures& frame = tracker.Track(pair.left, pair.right, 0.0);

  ASSERT_EQ(static_cast<int>(frame.features.size()), FeatureTrackerConfig{}.max_features);
  EXPECT_EQ(frame.detected, static_cast<int>(frame.features.size()));
  EXPECT_EQ(frame.tracked, 0);
  int with_disparity = 0, visible = 0, visible_matched = 0;
  double sum2 = 0.0;
  for (const FeatureObservation& f : frame.features) {
    const double truth = scene.TrueDisparity(X, f.uv_left);
    // Left of u = disparity the point is outside the right image; give the scan some room.
    const bool in_right_view = f.uv_left.x() - truth > 8.0;
    visible += in_right_view ? 1 : 0;
    if (f.disparity <= 0.0) continue;
    ++with_disparity;
    visible_matched += in_right_view ? 1 : 0;
    EXPECT_NEAR(f.disparity, truth, kDisparityTolerance) << "at " << f.uv_left.transpose();
    sum2 += (f.disparity - truth) * (f.disparity - truth);
  }
  EXPECT_GE(visible_matched, visible * 95 / 100);
  ASSERT_GT(with_disparity, 100);
  EXPECT_LT(std::sqrt(sum2 / with_disparity), 0.05);
  // A feature without a disparity was refused by the stereo checks or had no room to scan;
  // every refusal has one reason, and on this random texture few are ambiguities.
  EXPECT_LE(with_disparity + frame.stereo_rejected, static_cast<int>(frame.features.size()));
  EXPECT_EQ(frame.stereo_rejected,
            frame.stereo_ambiguous + frame.stereo_no_round_trip + frame.stereo_refine_failed);
  EXPECT_LE(frame.stereo_ambiguous, static_cast<int>(frame.features.size()) / 10);  // 9 of 150
}

// A texture that repeats along the rows (a checkerboard of 8 px squares, period 16 px) seen
// with a 20 px disparity: every shift by a period matches as well as the true one, so the
// left-right scan cannot choose, and the refusals are counted as ambiguous.
TEST(FeatureTracker, RepeatedTextureAlongTheRowsMakesStereoAmbiguous) {
  const StereoRig rig;
  cv::Mat left(rig.height, rig.width, CV_8UC1);
  for (int y = 0; y < left.rows; ++y) {
    for (int x = 0; x < left.cols; ++x) {
      left.at<unsigned char>(y, x) = ((x / 8 + y / 8) % 2 == 0) ? 200 : 50;
    }
  }
  constexpr int kDisparity = 20;
  cv::Mat right(left.size(), CV_8UC1, cv::Scalar(50));
  left(cv::Rect(kDisparity, 0, left.cols - kDisparity, left.rows))
      .copyTo(right(cv::Rect(0, 0, left.cols - kDisparity, left.rows)));
  FeatureTracker tracker(rig, FeatureTrackerConfig{});
  const FrameFeatures& frame = tracker.Track(left, right, 0.0);
  ASSERT_GT(frame.features.size(), 50u);
  int matched = 0;
  for (const FeatureObservation& f : frame.features) matched += f.disparity > 0.0 ? 1 : 0;
  EXPECT_EQ(frame.stereo_rejected,
            frame.stereo_ambiguous + frame.stereo_no_round_trip + frame.stereo_refine_failed);
  EXPECT_GT(frame.stereo_ambiguous, static_cast<int>(frame.features.size()) / 2);
  EXPECT_LT(matched, static_cast<int>(frame.features.size()) / 4);
}

TEST(FeatureTracker, TracksLandWhereTheHomographyMapsThem) {
  const Scene& scene = GetScene();
  const Pose3 X1 = StartPose();
  const Pose3 X2 = NextPose();
  const Scene::Pair p1 = scene.Render(X1);
  const Scene::Pair p2 = scene.Render(X2);
  const Mat3 H = PlaneImageToImage(scene.rig, X1, X2);
  const Mat3 R = RotationPrior(X1, X2);

  for (const bool with_prior : {true, false}) {
    SCOPED_TRACE(with_prior ? "with rotation prior" : "without rotation prior");
    FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});
    const std::map<std::uint64_t, Vec2> first = ById(tracker.Track(p1.left, p1.right, 0.0));
    const FrameFeatures& frame = tracker.Track(p2.left, p2.right, 0.14, with_prior ? &R : nullptr);
    int tracked = 0;
    double sum2 = 0.0;
    for (const FeatureObservation& f : frame.features) {
      const auto it = first.find(f.id);
      if (it == first.end()) continue;
      ++tracked;
      const double error = (f.uv_left - Apply(H, it->second)).norm();
      EXPECT_LT(error, kTrackTolerance) << "id " << f.id << " at " << f.uv_left.transpose();
      sum2 += error * error;
    }
    // Most features still in view are tracked (some are bucketed away or refused at the border).
    int in_view = 0;
    for (const auto& [id, uv] : first) in_view += InImage(Apply(H, uv), scene.rig, 12.0) ? 1 : 0;
    EXPECT_EQ(tracked, frame.tracked);
    EXPECT_GE(tracked, in_view * 85 / 100);
    ASSERT_GT(tracked, 0);
    EXPECT_LT(std::sqrt(sum2 / tracked), 0.15);
    EXPECT_LE(frame.rejected, 5);  // no real outliers in this scene
  }
}

TEST(FeatureTracker, IdsPersistForTrackedFeaturesAndAreNewForNewOnes) {
  const Scene& scene = GetScene();
  const Pose3 X1 = StartPose();
  const Pose3 X2 = NextPose();
  const Scene::Pair p1 = scene.Render(X1);
  const Scene::Pair p2 = scene.Render(X2);
  const Mat3 R = RotationPrior(X1, X2);
  FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});

  const FrameFeatures first = tracker.Track(p1.left, p1.right, 0.0);
  std::set<std::uint64_t> first_ids;
  for (const FeatureObservation& f : first.features) first_ids.insert(f.id);
  ASSERT_EQ(first_ids.size(), first.features.size());  // unique
  const std::uint64_t newest = *first_ids.rbegin();

  const FrameFeatures& second = tracker.Track(p2.left, p2.right, 0.14, &R);
  std::set<std::uint64_t> second_ids;
  int kept = 0, fresh = 0;
  for (const FeatureObservation& f : second.features) {
    second_ids.insert(f.id);
    if (first_ids.count(f.id) != 0) {
      ++kept;
    } else {
      EXPECT_GT(f.id, newest) << "a new feature reuses an old id";
      ++fresh;
    }
  }
  EXPECT_EQ(second_ids.size(), second.features.size());
  EXPECT_EQ(kept, second.tracked);
  EXPECT_EQ(fresh, second.detected);
  EXPECT_EQ(second.tracked + second.detected, static_cast<int>(second.features.size()));
  EXPECT_GT(kept, 100);
  EXPECT_GT(fresh, 0);  // the forward motion moved features out at the bottom
  // Everything that was there is accounted for: tracked, lost, rejected or bucketed away.
  EXPECT_LE(second.tracked + second.lost + second.rejected,
            static_cast<int>(first.features.size()));
}

TEST(FeatureTracker, MovingPatchIsRejectedAsOutliers) {
  const Scene& scene = GetScene();
  const Pose3 X1 = StartPose();
  const Pose3 X2 = NextPose();
  const Scene::Pair p1 = scene.Render(X1);
  Scene::Pair p2 = scene.Render(X2);
  const Mat3 H = PlaneImageToImage(scene.rig, X1, X2);
  const Mat3 R = RotationPrior(X1, X2);

  // Something in view moves on its own: in the second left image the region `patch` shows the
  // scene `offset` further along, i.e. its content moved by -offset against the ground.
  const cv::Rect patch(150, 60, 110, 80);
  const cv::Point offset(14, -10);
  const cv::Mat moved = p2.left(patch + offset).clone();
  moved.copyTo(p2.left(patch));

  FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});
  const std::map<std::uint64_t, Vec2> first = ById(tracker.Track(p1.left, p1.right, 0.0));
  const FrameFeatures& frame = tracker.Track(p2.left, p2.right, 0.14, &R);

  // The features that ride on the moving patch: their ground point lands well inside it (where
  // KLT follows the patch consistently both ways).
  cv::Rect inner = patch;
  inner.x += 10;
  inner.y += 10;
  inner.width -= 20;
  inner.height -= 20;
  int riding = 0;
  for (const auto& [id, uv] : first) {
    const Vec2 q = Apply(H, uv) - Vec2(offset.x, offset.y);
    riding += inner.contains(cv::Point(static_cast<int>(q.x()), static_cast<int>(q.y()))) ? 1 : 0;
  }
  ASSERT_GE(riding, 5);

  // None of them survives, they are counted, and the ground tracks are unaffected. A track
  // whose window straddles the patch's edge sees both motions and may be off by up to the
  // RANSAC threshold; the others keep the usual accuracy.
  cv::Rect outer = patch;
  outer.x -= 10;
  outer.y -= 10;
  outer.width += 20;
  outer.height += 20;
  const double threshold = FeatureTrackerConfig{}.ransac_threshold_px;
  int survivors = 0;
  for (const FeatureObservation& f : frame.features) {
    const auto it = first.find(f.id);
    if (it == first.end()) continue;
    ++survivors;
    const Vec2 truth = Apply(H, it->second);
    const bool near_edge =
        outer.contains(cv::Point(static_cast<int>(truth.x()), static_cast<int>(truth.y())));
    EXPECT_LT((f.uv_left - truth).norm(), near_edge ? threshold : kTrackTolerance)
        << "outlier kept: id " << f.id << " at " << f.uv_left.transpose();
  }
  EXPECT_GE(frame.rejected, riding);
  EXPECT_GT(survivors, 80);
}

TEST(FeatureTracker, BlankImageGivesNoFeaturesAndTrackingRecoversWithNewIds) {
  const Scene& scene = GetScene();
  const Scene::Pair p1 = scene.Render(StartPose());
  const Scene::Pair p2 = scene.Render(NextPose());
  FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});
  const FrameFeatures first = tracker.Track(p1.left, p1.right, 0.0);
  ASSERT_FALSE(first.features.empty());
  std::uint64_t newest = 0;
  for (const FeatureObservation& f : first.features) newest = std::max(newest, f.id);

  for (const int value : {0, 128}) {
    SCOPED_TRACE(value);
    const cv::Mat blank(scene.rig.height, scene.rig.width, CV_8UC1, cv::Scalar(value));
    const FrameFeatures& frame = tracker.Track(blank, blank, 0.14);
    EXPECT_TRUE(frame.features.empty());
    EXPECT_EQ(frame.tracked, 0);
    EXPECT_EQ(frame.detected, 0);
  }

  const FrameFeatures& recovered = tracker.Track(p2.left, p2.right, 0.28);
  EXPECT_EQ(recovered.tracked, 0);
  EXPECT_GT(static_cast<int>(recovered.features.size()), 100);
  for (const FeatureObservation& f : recovered.features) EXPECT_GT(f.id, newest);
}

TEST(FeatureTracker, FirstBlankFrameLosesEveryTrack) {
  const Scene& scene = GetScene();
  const Scene::Pair p1 = scene.Render(StartPose());
  FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});
  const int n = static_cast<int>(tracker.Track(p1.left, p1.right, 0.0).features.size());
  const cv::Mat black = cv::Mat::zeros(scene.rig.height, scene.rig.width, CV_8UC1);
  const FrameFeatures& frame = tracker.Track(black, black, 0.14);
  EXPECT_EQ(frame.lost + frame.rejected, n);
}

TEST(FeatureTracker, BadInputGivesAnEmptyFrameWithoutThrowing) {
  const Scene& scene = GetScene();
  const Scene::Pair p1 = scene.Render(StartPose());
  FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});
  ASSERT_FALSE(tracker.Track(p1.left, p1.right, 0.0).features.empty());

  cv::Mat color;
  cv::cvtColor(p1.left, color, cv::COLOR_GRAY2BGR);
  cv::Mat small;
  cv::resize(p1.right, small, cv::Size(160, 120));
  const cv::Mat tiny(10, 10, CV_8UC1, cv::Scalar(50));
  EXPECT_TRUE(tracker.Track(cv::Mat(), p1.right, 0.1).features.empty());
  EXPECT_TRUE(tracker.Track(color, p1.right, 0.2).features.empty());
  EXPECT_TRUE(tracker.Track(p1.left, small, 0.3).features.empty());
  EXPECT_TRUE(tracker.Track(tiny, tiny, 0.4).features.empty());
  // Good input again: a fresh start (the bad frames dropped the tracks).
  const FrameFeatures& frame = tracker.Track(p1.left, p1.right, 0.5);
  EXPECT_EQ(frame.tracked, 0);
  EXPECT_FALSE(frame.features.empty());
  // A pair of another size is accepted too (the grid follows the image).
  cv::Mat half_left, half_right;
  cv::resize(p1.left, half_left, cv::Size(160, 120), 0.0, 0.0, cv::INTER_AREA);
  cv::resize(p1.right, half_right, cv::Size(160, 120), 0.0, 0.0, cv::INTER_AREA);
  EXPECT_FALSE(tracker.Track(half_left, half_right, 0.6).features.empty());
}

TEST(FeatureTracker, BucketingSpreadsFeatures) {
  const Scene& scene = GetScene();
  const Pose3 X1 = StartPose();
  const Pose3 X2 = NextPose();
  const Mat3 R = RotationPrior(X1, X2);
  const FeatureTrackerConfig config;
  FeatureTracker tracker(scene.rig, config);
  const int cells = config.grid_cols * config.grid_rows;
  EXPECT_EQ(tracker.cell_quota(), (config.max_features + cells - 1) / cells);

  const Scene::Pair p1 = scene.Render(X1);
  const Scene::Pair p2 = scene.Render(X2);
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE(k);
    const FrameFeatures& frame =
        k == 0 ? tracker.Track(p1.left, p1.right, 0.0) : tracker.Track(p2.left, p2.right, 0.14, &R);
    std::vector<int> count(static_cast<std::size_t>(cells), 0);
    for (const FeatureObservation& f : frame.features) {
      ++count[static_cast<std::size_t>(
          tracker.CellOf(f.uv_left.x(), f.uv_left.y(), scene.rig.width, scene.rig.height))];
    }
    int occupied = 0;
    for (const int c : count) {
      EXPECT_LE(c, tracker.cell_quota());
      occupied += c > 0 ? 1 : 0;
    }
    // The whole view is textured ground: features in (nearly) every cell.
    EXPECT_GE(occupied, cells * 9 / 10);
    EXPECT_LE(static_cast<int>(frame.features.size()), config.max_features);
    // No two features closer than min_distance_px (less the mask's pixel rounding).
    for (std::size_t a = 0; a < frame.features.size(); ++a) {
      for (std::size_t b = a + 1; b < frame.features.size(); ++b) {
        EXPECT_GE((frame.features[a].uv_left - frame.features[b].uv_left).norm(),
                  config.min_distance_px - 1.0);
      }
    }
  }
}

TEST(FeatureTracker, WalkingSequenceStaysAccurate) {
  // Ten frames at 5 Hz and 0.35 m/s (7 cm a frame, the camera's configured rate), with sway.
  const Scene& scene = GetScene();
  std::vector<Pose3> poses;
  for (int k = 0; k < 10; ++k) {
    poses.push_back(GroundCameraPose(Vec3(0.07 * k, 0.01 * std::sin(k), 0.30),
                                     0.03 * std::sin(0.7 * k), 0.70 + 0.01 * std::cos(k),
                                     0.01 * std::sin(1.3 * k)));
  }
  FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});
  std::map<std::uint64_t, Vec2> previous;
  double worst_track = 0.0, worst_disparity = 0.0;
  int tracked = 0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Scene::Pair pair = scene.Render(poses[k]);
    const Mat3 R = RotationPrior(poses[k > 0 ? k - 1 : 0], poses[k]);
    const FrameFeatures& frame =
        tracker.Track(pair.left, pair.right, 0.2 * static_cast<double>(k), k > 0 ? &R : nullptr);
    if (k > 0) {
      const Mat3 H = PlaneImageToImage(scene.rig, poses[k - 1], poses[k]);
      for (const FeatureObservation& f : frame.features) {
        const auto it = previous.find(f.id);
        if (it == previous.end()) continue;
        worst_track = std::max(worst_track, (f.uv_left - Apply(H, it->second)).norm());
      }
      tracked += frame.tracked;
    }
    for (const FeatureObservation& f : frame.features) {
      if (f.disparity <= 0.0) continue;
      worst_disparity = std::max(worst_disparity,
                                 std::abs(f.disparity - scene.TrueDisparity(poses[k], f.uv_left)));
    }
    previous = ById(frame);
  }
  EXPECT_LT(worst_track, kTrackTolerance);
  EXPECT_LT(worst_disparity, kDisparityTolerance);
  // A 7 cm step moves the near ground ~45 px: about a quarter of the features leave the view
  // (or the bucketing) each frame.
  EXPECT_GT(tracked / 9, 100);
}

TEST(FeatureTracker, MonocularWhenTheRightImageIsBlank) {
  const Scene& scene = GetScene();
  const Pose3 X1 = StartPose();
  const Pose3 X2 = NextPose();
  const Scene::Pair p1 = scene.Render(X1);
  const Scene::Pair p2 = scene.Render(X2);
  const cv::Mat black = cv::Mat::zeros(scene.rig.height, scene.rig.width, CV_8UC1);
  const Mat3 H = PlaneImageToImage(scene.rig, X1, X2);
  const Mat3 R = RotationPrior(X1, X2);
  FeatureTracker tracker(scene.rig, FeatureTrackerConfig{});
  const FrameFeatures first = tracker.Track(p1.left, black, 0.0);
  ASSERT_EQ(static_cast<int>(first.features.size()), FeatureTrackerConfig{}.max_features);
  for (const FeatureObservation& f : first.features) EXPECT_LE(f.disparity, 0.0);
  // Tracking goes on without depths (RANSAC falls back to the fundamental matrix).
  const std::map<std::uint64_t, Vec2> before = ById(first);
  const FrameFeatures& frame = tracker.Track(p2.left, black, 0.14, &R);
  EXPECT_GT(frame.tracked, 100);
  for (const FeatureObservation& f : frame.features) {
    EXPECT_LE(f.disparity, 0.0);
    const auto it = before.find(f.id);
    if (it != before.end()) {
      EXPECT_LT((f.uv_left - Apply(H, it->second)).norm(), kTrackTolerance);
    }
  }
}

TEST(FeatureTracker, ConfigLoadsPrintsAndChecks) {
  const FeatureTrackerConfig defaults;
  const auto loaded = LoadConfigText<FeatureTrackerConfig>(ConfigToYaml(defaults), "test");
  EXPECT_EQ(loaded.max_features, defaults.max_features);
  EXPECT_EQ(loaded.refine_window_px, defaults.refine_window_px);
  EXPECT_DOUBLE_EQ(loaded.min_zncc, defaults.min_zncc);
  std::string text = ConfigToYaml(defaults);
  const std::string key = "stereo_patch_px: 7";
  ASSERT_NE(text.find(key), std::string::npos);
  text.replace(text.find(key), key.size(), "stereo_patch_px: 8");
  EXPECT_THROW(LoadConfigText<FeatureTrackerConfig>(text, "test"), ConfigError);
}

}  // namespace
}  // namespace weaver::vio
