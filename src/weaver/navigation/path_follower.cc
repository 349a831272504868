#include "weaver/navigation/path_follower.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "weaver/common/angles.h"

namespace weaver::navigation {
namespace {

/// The robot's position in the frame of one straight segment, (3) as read in the header.
struct SegmentFrame {
  double alpha = 0.0;  ///< straight-line angle a_k [rad]
  double s = 0.0;      ///< along-track distance remaining to p_{k+1} [m]
  double e = 0.0;      ///< cross-track error, left positive [m]
};

SegmentFrame Project(const Vec2& p_k, const Vec2& p_next, const Vec2& o) {
  const Vec2 t = (p_next - p_k).normalized();
  const Vec2 n(-t.y(), t.x());
  SegmentFrame f;
  f.alpha = std::atan2(t.y(), t.x());
  f.s = t.dot(p_next - o);
  f.e = n.dot(o - p_k);
  return f;
}

PathCommand Stopped(PathStatus status, int segment, bool finished) {
  PathCommand command;
  command.status = status;
  command.segment = segment;
  command.finished = finished;
  return command;
}

}  // namespace

const char* PathStatusName(PathStatus status) {
  switch (status) {
    case PathStatus::kTracking:
      return "tracking";
    case PathStatus::kOffPath:
      return "off-path";
    case PathStatus::kFinished:
      return "finished";
    case PathStatus::kNoPath:
      return "no-path";
    case PathStatus::kInvalidPose:
      return "invalid-pose";
  }
  return "unknown";
}

std::vector<Vec2> LapWaypoints(const std::vector<Vec2>& waypoints_W, int laps) {
  if (laps < 1) {
    throw std::invalid_argument("LapWaypoints: laps " + std::to_string(laps) + " must be >= 1");
  }
  if (waypoints_W.size() < 2) {
    throw std::invalid_argument("LapWaypoints: " + std::to_string(waypoints_W.size()) +
                                " waypoints, need at least 2");
  }
  std::vector<Vec2> path = waypoints_W;
  const auto n = static_cast<std::ptrdiff_t>(waypoints_W.size());
  for (int lap = 2; lap <= laps; ++lap) {
    // Each pass starts at the turning point the previous one ended on, so it is left out.
    if (lap % 2 == 0) {
      path.insert(path.end(), waypoints_W.rbegin() + 1, waypoints_W.rend());
    } else {
      path.insert(path.end(), waypoints_W.begin() + 1, waypoints_W.begin() + n);
    }
  }
  return path;
}

PathFollower::PathFollower(const PathFollowerConfig& config) : config_(config) {}

void PathFollower::SetPath(const std::vector<Vec2>& waypoints_W) {
  if (waypoints_W.size() < 2) {
    throw std::invalid_argument("path needs at least 2 waypoints, got " +
                                std::to_string(waypoints_W.size()));
  }
  for (std::size_t i = 0; i < waypoints_W.size(); ++i) {
    const Vec2& p = waypoints_W[i];
    if (!p.allFinite()) {
      throw std::invalid_argument("waypoint " + std::to_string(i) + " is not finite: [" +
                                  std::to_string(p.x()) + ", " + std::to_string(p.y()) + "]");
    }
    if (i > 0 && (p - waypoints_W[i - 1]).norm() < 1e-9) {
      throw std::invalid_argument("waypoints " + std::to_string(i - 1) + " and " +
                                  std::to_string(i) + " coincide at [" + std::to_string(p.x()) +
                                  ", " + std::to_string(p.y()) + "]");
    }
  }
  waypoints_W_ = waypoints_W;
  Reset();
}

void PathFollower::Reset() {
  segment_ = 0;
  finished_ = false;
}

PathCommand PathFollower::Update(const PlanarPose& pose) {
  if (waypoints_W_.size() < 2) return Stopped(PathStatus::kNoPath, 0, false);
  if (!pose.p_WB.allFinite() || !std::isfinite(pose.yaw)) {
    ++invalid_pose_count_;
    return Stopped(PathStatus::kInvalidPose, segment_, finished_);
  }
  if (finished_) return Finished(pose.p_WB);

  const Vec2& o = pose.p_WB;
  const int last_segment = static_cast<int>(waypoints_W_.size()) - 2;

  // Advance past every waypoint already reached (several in one tick if they are close).
  SegmentFrame f;
  for (;;) {
    const auto k = static_cast<std::size_t>(segment_);
    const Vec2& p_next = waypoints_W_[k + 1];
    f = Project(waypoints_W_[k], p_next, o);
    if (segment_ == last_segment) {
      if (f.s <= config_.goal_tolerance) {
        finished_ = true;
        return Finished(o);
      }
      break;
    }
    if ((o - p_next).norm() <= config_.next_radius || f.s <= 0.0) {
      ++segment_;
      continue;
    }
    break;
  }

  PathCommand command;
  command.segment = segment_;
  command.s = f.s;
  command.e = f.e;
  const double R = config_.acceptance_radius;
  const double v_y_max = config_.v_x_max / config_.v_y_max_ratio;
  if (std::abs(f.e) < R) {
    // Lookahead steering: the course aims at the point d ahead on the path, (5)-(8).
    const double d = std::sqrt(R * R - f.e * f.e);
    command.course = WrapToPi(f.alpha + std::atan2(-f.e, d));
    command.v_x = config_.v_x_max * f.s / std::sqrt(f.s * f.s + d * d);
    // Sideways correction only while nearly aligned with the path, (6)-(7).
    const double alpha_e = WrapToPi(f.alpha - pose.yaw);
    if (std::abs(alpha_e) < config_.alpha_e0) {
      command.v_y = -v_y_max * (f.e / R) * (1.0 - std::abs(alpha_e) / config_.alpha_e0);
    }
    command.status = PathStatus::kTracking;
  } else {
    // No intersection of the acceptance circle with the path: head straight back to it.
    command.course = WrapToPi(f.alpha - std::copysign(0.5 * kPi, f.e));
    command.v_x = config_.off_path_speed_ratio * config_.v_x_max;
    command.status = PathStatus::kOffPath;
  }

  // Heading autopilot (8), and no forward walking while facing away from the course.
  const double heading_error = WrapToPi(command.course - pose.yaw);
  if (config_.gate_vx_by_heading) command.v_x *= std::max(0.0, std::cos(heading_error));
  command.yaw_rate =
      std::clamp(config_.k_rot * heading_error, -config_.yaw_rate_max, config_.yaw_rate_max);
  return command;
}

PathCommand PathFollower::Finished(const Vec2& p_WB) const {
  // Report where the robot stopped relative to the last segment; the command is zero.
  const auto k = static_cast<std::size_t>(segment_);
  const SegmentFrame f = Project(waypoints_W_[k], waypoints_W_[k + 1], p_WB);
  PathCommand command = Stopped(PathStatus::kFinished, segment_, true);
  command.e = f.e;
  command.s = f.s;
  command.course = f.alpha;
  return command;
}

}  // namespace weaver::navigation
