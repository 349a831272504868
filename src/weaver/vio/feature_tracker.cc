#include "weaver/vio/feature_tracker.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "weaver/vio/row_disparity.h"

namespace weaver::vio {

namespace {

// A refinement that moves a KLT result or a scanned disparity by more than this has slid to
// another minimum [px].
constexpr double kMaxRefineShift = 2.0;
// The refinement stops when a step moves the patch centre and corners by less than this [px].
constexpr double kRefineEpsilon = 0.01;
// Shape limits of a refined patch, beyond which the warp has bent a wrong patch into shape:
// the disparity gradient limit of a surface (|dd/du|, |dd/dv| < 1, Burt and Julesz 1980), and
// a frame-to-frame scale change (singular values of A) of at most 1.5 (the near ground grows by
// ~1.2 in a 7 cm step).
constexpr double kMaxDisparityGradient = 1.0;
constexpr double kMaxScaleChange = 1.5;
// Corner response: cv::cornerMinEigenVal over this block with this Sobel aperture.
constexpr int kCornerBlock = 3;
constexpr int kCornerAperture = 3;

bool Inside(const cv::Point2f& p, int width, int height, int border) {
  return p.x >= static_cast<float>(border) && p.y >= static_cast<float>(border) &&
         p.x <= static_cast<float>(width - 1 - border) &&
         p.y <= static_cast<float>(height - 1 - border);
}

// Jacobian at pixel p of the homography H (pixel -> pixel).
Eigen::Matrix2d LocalJacobian(const Mat3& H, const Vec2& p) {
  const Vec3 q = H * Vec3(p.x(), p.y(), 1.0);
  if (!(std::abs(q.z()) > 1e-9)) return Eigen::Matrix2d::Identity();
  const double x = q.x() / q.z();
  const double y = q.y() / q.z();
  Eigen::Matrix2d J;
  J << H(0, 0) - x * H(2, 0), H(0, 1) - x * H(2, 1), H(1, 0) - y * H(2, 0), H(1, 1) - y * H(2, 1);
  J /= q.z();
  return J.allFinite() ? J : Eigen::Matrix2d::Identity();
}

float Distance(const cv::Point2f& a, const cv::Point2f& b) {
  const cv::Point2f d = a - b;
  return std::sqrt(d.x * d.x + d.y * d.y);
}

}  // namespace

FeatureTracker::FeatureTracker(const StereoRig& rig, const FeatureTrackerConfig& config)
    : rig_(rig), config_(config) {
  const int cells = std::max(1, config_.grid_cols) * std::max(1, config_.grid_rows);
  cell_quota_ = std::max(1, (config_.max_features + cells - 1) / cells);
  cell_count_.assign(static_cast<std::size_t>(cells), 0);
  const auto n = static_cast<std::size_t>(config_.max_features);
  points_.reserve(n);
  ids_.reserve(n);
  disparities_.reserve(n);
  frame_.features.reserve(n);
}

int FeatureTracker::CellOf(double u, double v, int width, int height) const {
  const int cols = std::max(1, config_.grid_cols);
  const int rows = std::max(1, config_.grid_rows);
  const int c =
      std::clamp(static_cast<int>(std::floor(u * cols / std::max(1, width))), 0, cols - 1);
  const int r =
      std::clamp(static_cast<int>(std::floor(v * rows / std::max(1, height))), 0, rows - 1);
  return r * cols + c;
}

void FeatureTracker::DropTracks() {
  points_.clear();
  ids_.clear();
  disparities_.clear();
  have_prev_ = false;
  have_motion_ = false;
}

void FeatureTracker::Reset() {
  DropTracks();
  frame_.features.clear();
}

const FrameFeatures& FeatureTracker::Track(const cv::Mat& left, const cv::Mat& right, double stamp,
                                           const Mat3* R_CprevC) {
  frame_.features.clear();
  frame_.stamp = stamp;
  frame_.tracked = frame_.detected = frame_.rejected = frame_.lost = frame_.stereo_rejected = 0;
  frame_.stereo_ambiguous = frame_.stereo_no_round_trip = frame_.stereo_refine_failed = 0;

  const int min_side = 2 * config_.border_px + 2;
  const bool good = !left.empty() && !right.empty() && left.type() == CV_8UC1 &&
                    right.type() == CV_8UC1 && left.size() == right.size() &&
                    left.cols > min_side && left.rows > min_side;
  if (!good) {
    DropTracks();
    return frame_;
  }
  if (left.size() != size_) {
    DropTracks();
    size_ = left.size();
    mask_.create(size_, CV_8UC1);
  }

  const cv::Size window(config_.klt_window_px, config_.klt_window_px);
  cv::buildOpticalFlowPyramid(left, left_pyramid_, window, config_.klt_levels, true,
                              cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);

  if (have_prev_ && !points_.empty()) {
    const double dt = stamp - prev_stamp_;
    TrackFrameToFrame(left, dt, R_CprevC);
    RejectOutliers(dt);
    // Keep the survivors, at their new positions.
    std::size_t n = 0;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      if (!keep_[i]) continue;
      points_[n] = next_points_[i];
      ids_[n] = ids_[i];
      disparities_[n] = disparities_[i];
      ++n;
    }
    points_.resize(n);
    ids_.resize(n);
    disparities_.resize(n);
  } else {
    DropTracks();
  }

  Bucket(left.cols, left.rows);
  frame_.tracked = static_cast<int>(points_.size());
  Detect(left);
  frame_.detected = static_cast<int>(points_.size()) - frame_.tracked;
  MatchStereo(left, right);
  WriteFrame(stamp);

  std::swap(prev_pyramid_, left_pyramid_);
  have_prev_ = true;
  prev_stamp_ = stamp;
  return frame_;
}

void FeatureTracker::TrackFrameToFrame(const cv::Mat& left, double dt, const Mat3* R_CprevC) {
  PredictMotion(dt, R_CprevC);
  const Mat3 H = PredictPoints();
  FlowBothWays();
  RefineTracks(left, H);
}

void FeatureTracker::PredictMotion(double dt, const Mat3* R_CprevC) {
  // Predicted motion x_now = R x_prev + t: the rotation from the gyro prior (else the last
  // motion's), the translation from the last motion at constant velocity (else none).
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  if (R_CprevC != nullptr) {
    R = R_CprevC->transpose();
  } else if (have_motion_) {
    R = motion_R_;
  }
  if (have_motion_ && motion_dt_ > 0.0 && dt > 0.0) {
    t = motion_t_ * std::min(dt / motion_dt_, 3.0);
  }
  predicted_R_ = R;
  predicted_t_ = t;
}

Mat3 FeatureTracker::PredictPoints() {
  // Starting points: a track with a stereo depth goes where the predicted motion moves its 3-D
  // point, one without where the rotation alone moves its pixel (H = K R K^-1, a point at
  // infinity).
  const Mat3& R = predicted_R_;
  const Vec3& t = predicted_t_;
  Mat3 K = Mat3::Identity();
  K(0, 0) = rig_.fx;
  K(1, 1) = rig_.fy;
  K(0, 2) = rig_.cx;
  K(1, 2) = rig_.cy;
  const Mat3 H = K * R * K.inverse();
  const bool predict_translation = t.squaredNorm() > 0.0;
  next_points_.assign(points_.begin(), points_.end());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Vec3 pixel(points_[i].x, points_[i].y, 1.0);
    Vec3 q = H * pixel;
    if (predict_translation && disparities_[i] > 0.0f) {
      const double z = rig_.fx * rig_.baseline / disparities_[i];
      q = K * (R * (K.inverse() * pixel * z) + t);
    }
    if (q.z() > 1e-9 && std::isfinite(q.x()) && std::isfinite(q.y())) {
      next_points_[i] =
          cv::Point2f(static_cast<float>(q.x() / q.z()), static_cast<float>(q.y() / q.z()));
    }
  }
  return H;
}

void FeatureTracker::FlowBothWays() {
  const cv::Size window(config_.klt_window_px, config_.klt_window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                  config_.klt_iterations, config_.klt_epsilon);
  cv::calcOpticalFlowPyrLK(prev_pyramid_, left_pyramid_, points_, next_points_, status_,
                           cv::noArray(), window, config_.klt_levels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  // The way back starts at the track's own start, so one pyramid level above the image does.
  back_points_.assign(points_.begin(), points_.end());
  cv::calcOpticalFlowPyrLK(left_pyramid_, prev_pyramid_, next_points_, back_points_, back_status_,
                           cv::noArray(), window, std::min(config_.klt_levels, 1), criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
}

void FeatureTracker::RefineTracks(const cv::Mat& left, const Mat3& H) {
  // Affine refinement of each surviving KLT result, the patch shape started from the rotation
  // prior's local Jacobian.
  const cv::Mat& prev = prev_pyramid_[0];
  const int half = config_.refine_window_px / 2;
  const std::size_t n = points_.size();
  keep_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    // KLT lost it, or cannot say where it is: its round trip does not close.
    if (!status_[i] || !back_status_[i] ||
        !(Distance(back_points_[i], points_[i]) <= static_cast<float>(config_.fb_check_px))) {
      ++frame_.lost;
      continue;
    }
    // No texture to align a patch with (or too near the border): KLT's answer stays.
    if (refiner_.SetTemplate(prev, points_[i], half, AffinePatchRefiner::Model::kAffine)) {
      PatchWarp warp;
      warp.centre = Vec2(next_points_[i].x, next_points_[i].y);
      warp.A = LocalJacobian(H, Vec2(points_[i].x, points_[i].y));
      double zncc = -1.0;
      const RefineStatus status =
          refiner_.Refine(left, config_.refine_iterations, kRefineEpsilon, &warp, &zncc);
      // The patch reached the border: it is leaving the view, and KLT's window was clipped.
      if (status == RefineStatus::kOutside) {
        ++frame_.lost;
        continue;
      }
      // Converged or not (the shape of a far, foreshortened patch can still creep after the
      // iteration cap while its centre has settled), the refined centre beats KLT's.
      const Vec2 klt(next_points_[i].x, next_points_[i].y);
      const Eigen::JacobiSVD<Eigen::Matrix2d> svd(warp.A);
      const Vec2& sigma = svd.singularValues();
      if ((warp.centre - klt).norm() > kMaxRefineShift || zncc < config_.min_zncc ||
          !(sigma[0] <= kMaxScaleChange && sigma[1] >= 1.0 / kMaxScaleChange)) {
        ++frame_.rejected;
        continue;
      }
      next_points_[i] =
          cv::Point2f(static_cast<float>(warp.centre.x()), static_cast<float>(warp.centre.y()));
    }
    if (!Inside(next_points_[i], size_.width, size_.height, config_.border_px)) {
      ++frame_.lost;
      continue;
    }
    keep_[i] = 1;
  }
}

void FeatureTracker::Bucket(int width, int height) {
  mask_.setTo(cv::Scalar(0));
  std::fill(cell_count_.begin(), cell_count_.end(), 0);
  const int radius = std::max(1, static_cast<int>(std::lround(config_.min_distance_px)));
  // Oldest first (the arrays are in id order): a long track beats a young one.
  std::size_t n = 0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const cv::Point2f& p = points_[i];
    const int cell = CellOf(p.x, p.y, width, height);
    const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, width - 1);
    const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, height - 1);
    if (cell_count_[cell] >= cell_quota_ || mask_.at<unsigned char>(y, x) != 0 ||
        static_cast<int>(n) >= config_.max_features) {
      continue;
    }
    ++cell_count_[cell];
    cv::circle(mask_, cv::Point(x, y), radius, cv::Scalar(255), cv::FILLED);
    points_[n] = p;
    ids_[n] = ids_[i];
    disparities_[n] = disparities_[i];
    ++n;
  }
  points_.resize(n);
  ids_.resize(n);
  disparities_.resize(n);
}

void FeatureTracker::Detect(const cv::Mat& left) {
  if (static_cast<int>(points_.size()) >= config_.max_features) return;
  bool any_room = false;
  for (const int count : cell_count_) any_room = any_room || count < cell_quota_;
  if (!any_room) return;

  if (!CollectCandidates(left)) return;
  IndexCandidatesByCell();
  AddCandidatesRoundRobin();
}

bool FeatureTracker::CollectCandidates(const cv::Mat& left) {
  // Corner responses and their 3x3 local maxima, on the half-resolution image of the KLT
  // pyramid where there is one (a quarter of the cost; a corner of its 3x3 block spans 6 x 6
  // pixels, about the patch the tracker follows). A corner at (x, y) there is the pixel
  // (2 x, 2 y) here (cv::pyrDown). Computing them only in the cells below their quota costs
  // more: nearly every cell is, and each call has its set-up.
  const bool half = config_.klt_levels >= 1 && left_pyramid_.size() >= 3;
  const cv::Mat& image = half ? left_pyramid_[2] : left;
  const int scale = half ? 2 : 1;
  cv::cornerMinEigenVal(image, response_, kCornerBlock, kCornerAperture);
  double strongest = 0.0;
  cv::minMaxLoc(response_, nullptr, &strongest);
  const double threshold = std::max(config_.quality_level * strongest, config_.min_corner_response);
  if (!(strongest > 0.0) || strongest < threshold) return false;  // black or uniform image
  cv::dilate(response_, dilated_, cv::Mat());

  const int width = left.cols;
  const int height = left.rows;
  const int border = std::max(config_.border_px, 1);
  const auto t = static_cast<float>(threshold);
  candidates_.clear();
  for (int yr = 0; yr < response_.rows; ++yr) {
    const int y = scale * yr;
    if (y < border || y >= height - border) continue;
    const float* r = response_.ptr<float>(yr);
    const float* d = dilated_.ptr<float>(yr);
    const unsigned char* m = mask_.ptr<unsigned char>(y);
    for (int xr = 0; xr < response_.cols; ++xr) {
      const int x = scale * xr;
      if (x < border || x >= width - border) continue;
      if (r[xr] >= t && r[xr] > 0.0f && r[xr] == d[xr] && m[x] == 0) {
        const int cell = CellOf(x, y, width, height);
        if (cell_count_[cell] < cell_quota_) candidates_.push_back({r[xr], x, y, cell});
      }
    }
  }
  return true;
}

void FeatureTracker::IndexCandidatesByCell() {
  // Per cell, strongest first.
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) {
    if (a.cell != b.cell) return a.cell < b.cell;
    if (a.response != b.response) return a.response > b.response;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  const int cells = static_cast<int>(cell_count_.size());
  cell_next_.assign(static_cast<std::size_t>(cells) + 1, static_cast<int>(candidates_.size()));
  for (int k = static_cast<int>(candidates_.size()) - 1; k >= 0; --k) {
    cell_next_[static_cast<std::size_t>(candidates_[k].cell)] = k;
  }
  for (int c = cells - 1; c >= 0; --c) {
    cell_next_[c] = std::min(cell_next_[c], cell_next_[c + 1]);
  }
  // cell_next_[c] .. cell_next_[c + 1] - 1 are cell c's candidates; cell_end_ keeps the ends
  // while cell_next_ advances.
  cell_end_.assign(cell_next_.begin() + 1, cell_next_.end());
}

void FeatureTracker::AddCandidatesRoundRobin() {
  const int cells = static_cast<int>(cell_count_.size());
  // Round robin over the cells, one corner per cell and round, so that the cap of
  // max_features spreads over the image instead of filling the most textured cells first.
  const int radius = std::max(1, static_cast<int>(std::lround(config_.min_distance_px)));
  bool added = true;
  while (added && static_cast<int>(points_.size()) < config_.max_features) {
    added = false;
    for (int c = 0; c < cells && static_cast<int>(points_.size()) < config_.max_features; ++c) {
      if (cell_count_[c] >= cell_quota_) continue;
      int& k = cell_next_[c];
      while (k < cell_end_[c]) {
        const Candidate& cand = candidates_[k++];
        if (mask_.at<unsigned char>(cand.y, cand.x) != 0) continue;
        ++cell_count_[c];
        cv::circle(mask_, cv::Point(cand.x, cand.y), radius, cv::Scalar(255), cv::FILLED);
        points_.emplace_back(static_cast<float>(cand.x), static_cast<float>(cand.y));
        ids_.push_back(next_id_++);
        disparities_.push_back(-1.0f);
        added = true;
        break;
      }
    }
  }
}

int FeatureTracker::ScanDisparity(const cv::Mat& left, const cv::Mat& right, const cv::Point2f& p,
                                  float prior) {
  RowScanWindow w;
  w.radius = config_.stereo_patch_px / 2;
  w.min_disparity = std::max(0, static_cast<int>(std::ceil(config_.min_disparity_px)));
  w.max_disparity = static_cast<int>(std::floor(config_.max_disparity_px));
  w.lo = w.min_disparity;
  w.hi = w.max_disparity;
  if (prior > 0.0f) {
    const int centre = static_cast<int>(std::lround(prior));
    const int half = static_cast<int>(std::ceil(config_.stereo_search_px));
    w.lo = std::max(w.lo, centre - half);
    w.hi = std::min(w.hi, centre + half);
  }
  w.uniqueness = config_.stereo_uniqueness;
  int d = -1;
  switch (ScanRowDisparity(left, right, static_cast<int>(std::lround(p.x)),
                           static_cast<int>(std::lround(p.y)), w, &sad_, &d)) {
    case RowScan::kMatched:
      return d;
    case RowScan::kAmbiguous:
      ++frame_.stereo_ambiguous;
      return -1;
    case RowScan::kNoRoundTrip:
      ++frame_.stereo_no_round_trip;
      return -1;
    case RowScan::kNoRoom:
      break;  // not a refusal
  }
  return -1;
}

void FeatureTracker::MatchStereo(const cv::Mat& left, const cv::Mat& right) {
  const int half = config_.refine_window_px / 2;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const float prior = disparities_[i];
    disparities_[i] = -1.0f;
    const int d0 = ScanDisparity(left, right, points_[i], prior);
    if (d0 < 0) continue;
    if (!refiner_.SetTemplate(left, points_[i], half, AffinePatchRefiner::Model::kStereo)) {
      ++frame_.stereo_refine_failed;
      continue;
    }
    PatchWarp warp;
    warp.centre = Vec2(static_cast<double>(points_[i].x) - d0, points_[i].y);
    double zncc = -1.0;
    const RefineStatus status =
        refiner_.Refine(right, config_.refine_iterations, kRefineEpsilon, &warp, &zncc);
    const double disparity = points_[i].x - warp.centre.x();
    const bool ok = status == RefineStatus::kOk && zncc >= config_.min_zncc &&
                    std::abs(1.0 - warp.A(0, 0)) < kMaxDisparityGradient &&
                    std::abs(warp.A(0, 1)) < kMaxDisparityGradient &&
                    std::abs(warp.centre.y() - points_[i].y) <= config_.max_row_error_px &&
                    std::abs(disparity - d0) <= kMaxRefineShift &&
                    disparity >= config_.min_disparity_px && disparity <= config_.max_disparity_px;
    if (ok) {
      disparities_[i] = static_cast<float>(disparity);
    } else {
      ++frame_.stereo_refine_failed;
    }
  }
  frame_.stereo_rejected =
      frame_.stereo_ambiguous + frame_.stereo_no_round_trip + frame_.stereo_refine_failed;
}

void FeatureTracker::WriteFrame(double stamp) {
  frame_.stamp = stamp;
  frame_.features.resize(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    FeatureObservation& f = frame_.features[i];
    f.id = ids_[i];
    f.uv_left = Vec2(points_[i].x, points_[i].y);
    f.disparity = disparities_[i] > 0.0f ? static_cast<double>(disparities_[i]) : -1.0;
  }
}

}  // namespace weaver::vio
