#pragma once
/// The feature front end of the stereo-visual-inertial-leg odometry: Shi-Tomasi corners in the
/// left image of a rectified stereo pair, tracked frame to frame by pyramidal KLT, matched left
/// to right on the same row, every match refined to sub-pixel by an affine patch alignment,
/// with outlier rejection; hands FrameFeatures (vio_types.h) to the estimator.
///
/// One Track() per stereo pair, in this order:
///  1. Frame to frame: pyramidal KLT (cv::calcOpticalFlowPyrLK) of the live tracks from the
///     previous left image into this one, started where the predicted motion puts them: the
///     gyro's rotation (R_CprevC, else the last frame's), and for a track with a stereo depth
///     the last frame's translation at constant velocity (the near ground moves ~45 px per
///     frame at 5 Hz). KLT back from where they landed; a track KLT loses, whose round trip
///     misses its start by more than fb_check_px, or that leaves the image is lost. Then the
///     affine refinement (AffinePatchRefiner) of each survivor: rejected as an outlier if it
///     correlates below min_zncc, moves more than 2 px from KLT's answer or changes scale by
///     more than 1.5.
///  2. Outliers among the surviving tracks (moving things, patches that fool KLT consistently
///     both ways): RANSAC of the camera motion by P3P on the tracks that had a stereo depth in
///     the previous frame (3-D point there, pixel here); for the tracks without one, the
///     epipolar line of that motion and the depth sign (in front of both cameras). Not the
///     fundamental matrix: the view is mostly ground, a plane, for which F is degenerate (a
///     two-parameter family fits every plane point) and RANSAC then picks the member that also
///     fits a coherently moving patch; P3P on stereo points is not degenerate on a plane.
///     Below ransac_min_points depth tracks it falls back to F (RANSAC) on all tracks, below
///     that to no check.
///  3. Bucketing: the image is a grid_cols x grid_rows grid; each cell holds at most
///     ceil(max_features / cells) features, none closer than min_distance_px to another. Older
///     tracks (smaller ids) win; surplus younger ones are dropped.
///  4. Top-up: new corners in cells under their quota, away from the existing features, up to
///     max_features in all, one per cell and round (strongest first within a cell) so that the
///     cap spreads over the image; each gets a new id.
///  5. Stereo, for every feature: an integer SAD scan along the same row of the right image,
///     over [min, max] disparity for a new feature and +-stereo_search_px around the disparity
///     the RANSAC motion predicts for a tracked one; refused unless the best beats every
///     non-neighbouring disparity by stereo_uniqueness and the reverse scan (that right patch
///     along the left row) comes back to it (a point whose match is outside the right view
///     finds some other patch). Then the affine refinement under the row-preserving warp of a
///     rectified pair; refused unless it correlates above min_zncc, |v_r - v_l| <=
///     max_row_error_px, the disparity lies in range and its gradient below 1 (a surface). A
///     refused feature stays, monocular, with disparity -1.
///
/// Camera-rate component (not the control tick): every buffer is a member reused from frame to
/// frame; OpenCV allocates internally in the corner detector and the RANSAC only. Never throws
/// for image content: a black or uniform image gives no features (and loses every track), a
/// missing, mis-sized or non-gray image gives an empty frame and drops the tracks.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "weaver/common/config.h"
#include "weaver/common/types.h"
#include "weaver/vio/affine_patch_refiner.h"
#include "weaver/vio/feature_tracker_config.h"
#include "weaver/vio/vio_types.h"

namespace weaver::vio {

/// Tracks features through a sequence of rectified stereo pairs; see the file comment.
class FeatureTracker {
 public:
  /// Setup (allocates nothing that depends on the images yet). The rig's intrinsics and
  /// baseline give the stereo depths of the RANSAC and the rotation prior's homography.
  FeatureTracker(const StereoRig& rig, const FeatureTrackerConfig& config);

  /// One rectified stereo pair, gray 8-bit (CV_8UC1), same size, top row first, exposed at
  /// `stamp` [s] (the constant-velocity prediction scales the last motion by the time between
  /// frames). `R_CprevC` (optional) rotates a bearing of this frame's left camera into the
  /// previous frame's (gyro prior); without it the last frame's rotation is assumed again. The
  /// result stays valid until the next Track() or Reset().
  const FrameFeatures& Track(const cv::Mat& left, const cv::Mat& right, double stamp,
                             const Mat3* R_CprevC = nullptr);

  /// Drops every track (after a loss); the next frame starts afresh, with new ids.
  void Reset();

  /// The last frame's result.
  const FrameFeatures& frame() const { return frame_; }
  /// The configuration.
  const FeatureTrackerConfig& config() const { return config_; }
  /// Most features one bucketing cell holds: ceil(max_features / (grid_cols * grid_rows)).
  int cell_quota() const { return cell_quota_; }
  /// Bucketing cell (row-major, grid_cols per row) of pixel `uv` in an image of `width` x
  /// `height` [px]; pixels outside are clamped to the border cells.
  int CellOf(double u, double v, int width, int height) const;

 private:
  void DropTracks();
  void TrackFrameToFrame(const cv::Mat& left, double dt, const Mat3* R_CprevC);
  /// predicted_R_, predicted_t_ from the gyro prior and the last motion.
  void PredictMotion(double dt, const Mat3* R_CprevC);
  /// next_points_ where the predicted motion takes the tracks; returns H = K R K^-1.
  Mat3 PredictPoints();
  /// Pyramidal KLT forward (status_, next_points_) and back (back_status_, back_points_).
  void FlowBothWays();
  /// The round-trip check, the affine patch refinement and the border check: keep_.
  void RefineTracks(const cv::Mat& left, const Mat3& H);
  void RejectOutliers(double dt);
  /// Share of object_points_ that `R`, `t` reproject onto image_points_ within the threshold.
  int CollectDepthTracks();
  bool SolveMotion(Mat3* R, Vec3* t);
  bool RefineFromPrediction(const cv::Matx33d& K, cv::Vec3d* rvec, cv::Vec3d* tvec);
  void RejectDepthTracksByMotion(const Mat3& R, const Vec3& t);
  void RejectTracksOffTheEpipolarLines(const Mat3& R, const Vec3& t);
  void RejectByFundamentalMatrix();
  double ReprojectionError2(std::size_t k, const Mat3& R, const Vec3& t, double* z) const;
  double InlierShare(const Mat3& R, const Vec3& t) const;
  void Bucket(int width, int height);
  void Detect(const cv::Mat& left);
  /// candidates_: corner-response maxima above the threshold in cells below their quota;
  /// false for a black or uniform image.
  bool CollectCandidates(const cv::Mat& left);
  /// Sorts candidates_ by cell, strongest first, and sets cell_next_ / cell_end_.
  void IndexCandidatesByCell();
  /// Takes one corner per cell and round until max_features or no cell has a free corner.
  void AddCandidatesRoundRobin();
  void MatchStereo(const cv::Mat& left, const cv::Mat& right);
  /// Integer disparity of the best SAD match of the patch at `p` along its row, or -1. A
  /// refusal is counted by its reason in frame_; a patch or search range that does not fit the
  /// image is not a refusal.
  int ScanDisparity(const cv::Mat& left, const cv::Mat& right, const cv::Point2f& p, float prior);
  void WriteFrame(double stamp);

  StereoRig rig_;
  FeatureTrackerConfig config_;
  int cell_quota_ = 1;
  std::uint64_t next_id_ = 1;
  cv::Size size_;           ///< size of the last good pair
  bool have_prev_ = false;  ///< prev_pyramid_ holds the last left image
  double prev_stamp_ = 0.0;
  // The last frame-to-frame motion RANSAC found (x_now = R x_prev + t, camera frames) and the
  // time it spanned: a constant-velocity prediction of the next one.
  bool have_motion_ = false;
  Mat3 motion_R_ = Mat3::Identity();
  Vec3 motion_t_ = Vec3::Zero();
  double motion_dt_ = 0.0;
  // This frame's predicted motion (TrackFrameToFrame), the starting guess of the pose
  // refinement when the RANSAC's own pose does not hold.
  Mat3 predicted_R_ = Mat3::Identity();
  Vec3 predicted_t_ = Vec3::Zero();

  // Live tracks, oldest first (ids ascending): position in the last frame, id, disparity in
  // the last frame (<= 0: none; between RejectOutliers and MatchStereo the disparity the
  // motion predicts for this frame).
  std::vector<cv::Point2f> points_;
  std::vector<std::uint64_t> ids_;
  std::vector<float> disparities_;

  // Reused per-frame buffers.
  std::vector<cv::Mat> prev_pyramid_, left_pyramid_;
  AffinePatchRefiner refiner_;
  std::vector<cv::Point2f> next_points_, back_points_;
  std::vector<unsigned char> status_, back_status_;
  std::vector<unsigned char> keep_;
  std::vector<cv::Point3f> object_points_, object_inliers_;
  std::vector<cv::Point2f> image_points_, image_inliers_, ransac_prev_, ransac_next_;
  std::vector<int> ransac_index_, inliers_;
  std::vector<unsigned char> ransac_mask_;
  cv::Mat mask_;  ///< 255 within min_distance_px of a feature
  std::vector<int> cell_count_;
  cv::Mat response_, dilated_;
  struct Candidate {
    float response;
    int x;
    int y;
    int cell;
  };
  std::vector<Candidate> candidates_;
  std::vector<int> cell_next_, cell_end_;
  std::vector<std::uint16_t> sad_;
  FrameFeatures frame_;
};

}  // namespace weaver::vio
