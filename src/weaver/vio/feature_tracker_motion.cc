#include <algorithm>
#include <cmath>
#include <cstddef>
#include <opencv2/calib3d.hpp>

#include "weaver/vio/feature_tracker.h"

// The feature tracker's outlier rejection by the camera motion (feature_tracker.h, step 2):
// P3P RANSAC on the tracks with a stereo depth, the epipolar lines of that motion for the rest,
// the fundamental matrix as the fallback.

namespace weaver::vio {

namespace {

// Mono tracks whose two rays meet at less than this parallax [rad] get no depth-sign check.
constexpr double kMinCheiralityParallax = 0.005;
// The rotation matrix and translation of an OpenCV Rodrigues vector and translation.
void FromRodrigues(const cv::Vec3d& rvec, const cv::Vec3d& tvec, Mat3* R, Vec3* t) {
  cv::Matx33d R_cv;
  cv::Rodrigues(rvec, R_cv);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) (*R)(r, c) = R_cv(r, c);
  }
  *t = Vec3(tvec[0], tvec[1], tvec[2]);
}

}  // namespace

// Outlier rejection of this frame's tracks: against the motion P3P RANSAC finds from the tracks
// with a stereo depth, or, with too few of those, against a fundamental matrix.
void FeatureTracker::RejectOutliers(double dt) {
  const int kept = CollectDepthTracks();
  have_motion_ = false;
  if (static_cast<int>(object_points_.size()) >= config_.ransac_min_points) {
    Mat3 R;
    Vec3 t;
    if (!SolveMotion(&R, &t)) return;
    have_motion_ = true;
    motion_R_ = R;
    motion_t_ = t;
    motion_dt_ = dt;
    RejectDepthTracksByMotion(R, t);
    RejectTracksOffTheEpipolarLines(R, t);
    return;
  }
  if (kept >= config_.ransac_min_points) RejectByFundamentalMatrix();
}

// Tracks with a stereo depth in the previous frame: 3-D point there, pixel here. Returns the
// number of live tracks.
int FeatureTracker::CollectDepthTracks() {
  const double fb = rig_.fx * rig_.baseline;
  object_points_.clear();
  image_points_.clear();
  ransac_index_.clear();
  int kept = 0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!keep_[i]) continue;
    ++kept;
    if (!(disparities_[i] > 0.0f)) continue;
    const double z = fb / disparities_[i];
    object_points_.emplace_back(static_cast<float>((points_[i].x - rig_.cx) / rig_.fx * z),
                                static_cast<float>((points_[i].y - rig_.cy) / rig_.fy * z),
                                static_cast<float>(z));
    image_points_.push_back(next_points_[i]);
    ransac_index_.push_back(static_cast<int>(i));
  }
  return kept;
}

// The motion of the depth tracks by P3P RANSAC, checked against its own inliers (the refit
// solvePnPRansac returns can fail on a plane), else refined from the predicted motion. False
// when there is no model (tracks kept) or only a consensus (the depth tracks outside it are
// dropped, nothing else is checked).
bool FeatureTracker::SolveMotion(Mat3* R, Vec3* t) {
  const cv::Matx33d K(rig_.fx, 0.0, rig_.cx, 0.0, rig_.fy, rig_.cy, 0.0, 0.0, 1.0);
  cv::Vec3d rvec, tvec;
  bool ok = false;
  inliers_.clear();
  try {
    ok = cv::solvePnPRansac(object_points_, image_points_, K, cv::noArray(), rvec, tvec, false,
                            config_.ransac_iterations,
                            static_cast<float>(config_.ransac_threshold_px),
                            config_.ransac_confidence, inliers_, cv::SOLVEPNP_P3P);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok || inliers_.empty()) return false;  // no model: keep the tracks rather than guess
  ransac_mask_.assign(object_points_.size(), 0);
  for (const int k : inliers_) {
    if (k >= 0 && k < static_cast<int>(ransac_mask_.size())) ransac_mask_[k] = 1;
  }
  const double share =
      static_cast<double>(inliers_.size()) / static_cast<double>(object_points_.size());
  FromRodrigues(rvec, tvec, R, t);
  bool pose_ok = R->allFinite() && t->allFinite() && InlierShare(*R, *t) >= 0.9 * share;
  if (!pose_ok && RefineFromPrediction(K, &rvec, &tvec)) {
    FromRodrigues(rvec, tvec, R, t);
    pose_ok = R->allFinite() && t->allFinite() && InlierShare(*R, *t) >= 0.9 * share;
  }
  if (!pose_ok) {
    for (std::size_t k = 0; k < ransac_mask_.size(); ++k) {
      if (ransac_mask_[k]) continue;
      keep_[static_cast<std::size_t>(ransac_index_[k])] = 0;
      ++frame_.rejected;
    }
  }
  return pose_ok;
}

// solvePnP on the RANSAC inliers, started from the predicted motion.
bool FeatureTracker::RefineFromPrediction(const cv::Matx33d& K, cv::Vec3d* rvec, cv::Vec3d* tvec) {
  object_inliers_.clear();
  image_inliers_.clear();
  for (std::size_t k = 0; k < ransac_mask_.size(); ++k) {
    if (!ransac_mask_[k]) continue;
    object_inliers_.push_back(object_points_[k]);
    image_inliers_.push_back(image_points_[k]);
  }
  cv::Matx33d guess;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) guess(r, c) = predicted_R_(r, c);
  }
  cv::Rodrigues(guess, *rvec);
  *tvec = cv::Vec3d(predicted_t_.x(), predicted_t_.y(), predicted_t_.z());
  try {
    return object_inliers_.size() >= 4 &&
           cv::solvePnP(object_inliers_, image_inliers_, K, cv::noArray(), *rvec, *tvec, true,
                        cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception&) {
    return false;
  }
}

// Depth tracks the motion does not reproject are outliers; the others' stereo scan starts at
// the disparity the motion predicts for them.
void FeatureTracker::RejectDepthTracksByMotion(const Mat3& R, const Vec3& t) {
  const double fb = rig_.fx * rig_.baseline;
  const double threshold2 = config_.ransac_threshold_px * config_.ransac_threshold_px;
  for (std::size_t k = 0; k < object_points_.size(); ++k) {
    const auto i = static_cast<std::size_t>(ransac_index_[k]);
    double z = 0.0;
    if (!(ReprojectionError2(k, R, t, &z) <= threshold2)) {
      keep_[i] = 0;
      ++frame_.rejected;
      continue;
    }
    disparities_[i] = static_cast<float>(fb / z);
  }
}

// Tracks without depth: distance from the epipolar line of the motion, E = [t]x R with
// x_now = R x_prev + t (normalised coordinates), and the depth sign.
void FeatureTracker::RejectTracksOffTheEpipolarLines(const Mat3& R, const Vec3& t) {
  Mat3 tx;
  tx << 0.0, -t.z(), t.y(), t.z(), 0.0, -t.x(), -t.y(), t.x(), 0.0;
  const Mat3 E = tx * R;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!keep_[i] || disparities_[i] > 0.0f) continue;
    const Vec3 xp((points_[i].x - rig_.cx) / rig_.fx, (points_[i].y - rig_.cy) / rig_.fy, 1.0);
    const Vec3 xn((next_points_[i].x - rig_.cx) / rig_.fx, (next_points_[i].y - rig_.cy) / rig_.fy,
                  1.0);
    const Vec3 line = E * xp;
    const double norm = std::hypot(line.x(), line.y());
    if (norm < 1e-12) continue;
    const double distance_px = std::abs(xn.dot(line)) / norm * rig_.fx;
    // In front of both cameras: z_prev xn x (R xp) = -(xn x t) gives the depth in the previous
    // frame; along the epipolar line a track can still run the wrong way.
    const Vec3 Rxp = R * xp;
    const Vec3 c = xn.cross(Rxp);
    const double parallax = c.norm() / (xn.norm() * Rxp.norm());
    bool behind = false;
    if (parallax > kMinCheiralityParallax) {
      const double z_prev = -c.dot(xn.cross(t)) / c.squaredNorm();
      behind = !(z_prev > 0.0) || !((z_prev * Rxp + t).z() > 0.0);
    }
    if (distance_px > config_.ransac_threshold_px || behind) {
      keep_[i] = 0;
      ++frame_.rejected;
    }
  }
}

// Few stereo depths: the fundamental matrix on every surviving track (see the file comment for
// its weakness on a plane).
void FeatureTracker::RejectByFundamentalMatrix() {
  ransac_prev_.clear();
  ransac_next_.clear();
  ransac_index_.clear();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!keep_[i]) continue;
    ransac_prev_.push_back(points_[i]);
    ransac_next_.push_back(next_points_[i]);
    ransac_index_.push_back(static_cast<int>(i));
  }
  cv::Mat F;
  try {
    F = cv::findFundamentalMat(ransac_prev_, ransac_next_, cv::FM_RANSAC,
                               config_.ransac_threshold_px, config_.ransac_confidence,
                               config_.ransac_iterations, ransac_mask_);
  } catch (const cv::Exception&) {
    F.release();
  }
  if (F.rows != 3 || F.cols != 3 || ransac_mask_.size() != ransac_prev_.size()) return;
  for (std::size_t k = 0; k < ransac_mask_.size(); ++k) {
    if (ransac_mask_[k]) continue;
    keep_[static_cast<std::size_t>(ransac_index_[k])] = 0;
    ++frame_.rejected;
  }
}

// Squared reprojection error [px^2] of depth track k under the motion (R, t), and its depth
// after it (*z); infinite behind the camera.
double FeatureTracker::ReprojectionError2(std::size_t k, const Mat3& R, const Vec3& t,
                                          double* z) const {
  const Vec3 X = R * Vec3(object_points_[k].x, object_points_[k].y, object_points_[k].z) + t;
  *z = X.z();
  if (!(X.z() > 0.0)) return std::numeric_limits<double>::infinity();
  const double du = rig_.fx * X.x() / X.z() + rig_.cx - image_points_[k].x;
  const double dv = rig_.fy * X.y() / X.z() + rig_.cy - image_points_[k].y;
  return du * du + dv * dv;
}

double FeatureTracker::InlierShare(const Mat3& R, const Vec3& t) const {
  if (object_points_.empty()) return 0.0;
  const double threshold2 = config_.ransac_threshold_px * config_.ransac_threshold_px;
  int inliers = 0;
  for (std::size_t k = 0; k < object_points_.size(); ++k) {
    double z = 0.0;
    inliers += ReprojectionError2(k, R, t, &z) <= threshold2 ? 1 : 0;
  }
  return static_cast<double>(inliers) / static_cast<double>(object_points_.size());
}

}  // namespace weaver::vio
