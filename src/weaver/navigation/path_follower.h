#pragma once
/// Lookahead-based path follower for straight segments between waypoints (paper sec 4.1.2,
/// eqs (3)-(8), Appendix A; Breivik and Fossen 2009).
///
/// How each printed equation is read (the printed signs of (3), (5) and (8) are inconsistent):
///  - World frame W is z-up, yaw counter-clockwise; the body frame B has x forward, y left.
///  - (3) As printed, the first row mixes signs (cos a dx - sin a dy) and, taken literally, makes
///    s negative before p_{k+1}, so V_x of (5) would be negative. Read: with the unit tangent
///    t = (cos a_k, sin a_k) and the left normal n = (-sin a_k, cos a_k),
///      s = t . (p_{k+1} - o)   along-track distance REMAINING to p_{k+1}, > 0 before it,
///      e = n . (o - p_k)       cross-track error, > 0 when the robot is LEFT of the path.
///    The printed second row is -e: it measures positive to the right.
///  - (4) unchanged: drive e -> 0 (s -> 0 happens per segment, then the next one is taken).
///  - (5) V_x = V_x,max s / sqrt(s^2 + d^2) with d = sqrt(R^2 - e^2): ramps to zero at p_{k+1}.
///    Added (gate_vx_by_heading, default on): V_x is multiplied by max(0, cos(chi_d - q_yaw)),
///    so the robot turns on the spot instead of walking away from the path when it faces away.
///  - (6) V_y = V_y,max e / |a_e| is dimensionally odd, has the sign of the printed (right
///    positive) e and is unbounded as a_e -> 0, jumping to 0 at |a_e| = a_e0. Read (bounded,
///    continuous, largest when aligned, as the printed form intends):
///      V_y = -V_y,max (e / R) (1 - |a_e| / a_e0)  if |a_e| < a_e0,  else 0,
///    with V_y,max = V_x,max / v_y_max_ratio; |V_y| <= V_y,max since |e| < R on this branch.
///  - (7) a_e = wrap(a_k - q_yaw).
///  - (8) The desired course is chi_d = a_k + atan(-e / d) (with our e: steers back toward the
///    path from either side). The printed leading minus sign would make the heading diverge; the
///    yaw rate is read as q_yaw_dot = K_rot wrap(chi_d - q_yaw), saturated at yaw_rate_max
///    (the paper gives no limit; a walking hexapod cannot turn at K_rot * pi rad/s).
///  - Segment switching: ||o - p_{k+1}|| <= R_next (paper), or s <= 0 (the robot passed the
///    waypoint outside the R_next circle; added so it never walks back to it).
///  - Final waypoint (paper silent): finished once s <= goal_tolerance; the command is then zero.
///  - |e| >= R (the acceptance circle misses the path; the paper asks a planner to replan): the
///    follower steers straight back, chi_d = a_k - sign(e) pi/2, with V_y = 0 and
///    V_x = off_path_speed_ratio V_x,max (heading-gated); status kOffPath.
///
/// Control-rate code: Update() does no heap allocation, no I/O and never throws.

#include <cstdint>
#include <vector>

#include "weaver/common/config.h"
#include "weaver/common/types.h"

namespace weaver::navigation {

/// Path follower parameters; YAML section "path_follower" (Appendix A).
struct PathFollowerConfig {
  double v_x_max = 0.35;              ///< V_x,max of (5) [m/s]
  double v_y_max_ratio = 10.0;        ///< V_x,max / V_y,max (Appendix A) [-]
  double acceptance_radius = 1.0;     ///< R, radius of the circle of acceptance, (5) [m]
  double next_radius = 0.5;           ///< R_next, waypoint switching radius [m]
  double k_rot = 1.0;                 ///< K_rot, heading P-gain of (8) [1/s]
  double alpha_e0 = 0.6;              ///< a_e0, heading error range with sideways motion, (6) [rad]
  double yaw_rate_max = 0.5;          ///< yaw-rate command saturation (choice) [rad/s]
  double goal_tolerance = 0.05;       ///< along-track distance at which the last waypoint counts
                                      ///< as reached (choice) [m]
  double off_path_speed_ratio = 0.5;  ///< V_x / V_x,max when |e| >= R (choice) [-]
  bool gate_vx_by_heading = true;     ///< scale V_x by max(0, cos(heading error)) (choice)

  /// The single field list: loading, printing and validation (common/config.h).
  template <class V>
  void VisitFields(V& v) {
    v.Field("v_x_max", v_x_max,
            {"m/s",
             {0.0, 2.0},
             "V_x,max of (5); paper gives only the ratio, 0.35 = its flat-ground maximum speed"});
    v.Field("v_y_max_ratio", v_y_max_ratio, {"-", {1.0, 1000.0}, "V_x,max / V_y,max (Appendix A)"});
    v.Field("acceptance_radius", acceptance_radius,
            {"m", {0.01, 100.0}, "R, circle of acceptance of (5), (8)"});
    v.Field("next_radius", next_radius, {"m", {0.01, 100.0}, "R_next, waypoint switching radius"});
    v.Field("k_rot", k_rot, {"1/s", {0.0, 100.0}, "K_rot, heading P-gain of (8)"});
    v.Field("alpha_e0", alpha_e0,
            {"rad", {0.0, 3.1416}, "heading error range with sideways motion, (6)"});
    v.Field("yaw_rate_max", yaw_rate_max,
            {"rad/s", {0.01, 10.0}, "yaw-rate command saturation (not in the paper)"});
    v.Field("goal_tolerance", goal_tolerance,
            {"m",
             {0.001, 10.0},
             "last waypoint reached when along-track distance <= this (not in the paper)"});
    v.Field("off_path_speed_ratio", off_path_speed_ratio,
            {"-",
             {0.0, 1.0},
             "V_x / V_x,max while |e| >= R, steering straight back (not in the paper)"});
    v.Field("gate_vx_by_heading", gate_vx_by_heading,
            {"-", {}, "scale V_x by max(0, cos(course - yaw)) (not in the paper)"});
  }

  /// The goal tolerance must lie inside the acceptance circle.
  void Check(ConfigProblems& problems) const {
    if (goal_tolerance >= acceptance_radius) {
      problems.Add("goal_tolerance", "must be below acceptance_radius");
    }
  }
};

/// Outcome of one path follower update.
enum class PathStatus : std::uint8_t {
  kTracking = 0,     ///< lookahead steering (3)-(8)
  kOffPath = 1,      ///< |e| >= R: steering straight back to the path
  kFinished = 2,     ///< last waypoint reached; zero command
  kNoPath = 3,       ///< SetPath was not called; zero command
  kInvalidPose = 4,  ///< non-finite pose rejected; zero command
};

/// Velocity command and path-frame state from one update.
struct PathCommand {
  double v_x = 0.0;                         ///< forward velocity V_x in B [m/s]
  double v_y = 0.0;                         ///< sideways velocity V_y in B (left positive) [m/s]
  double yaw_rate = 0.0;                    ///< q_yaw_dot about z [rad/s]
  double e = 0.0;                           ///< cross-track error, left of the path positive [m]
  double s = 0.0;                           ///< along-track distance remaining to p_{k+1} [m]
  double course = 0.0;                      ///< desired course chi_d [rad]
  int segment = 0;                          ///< k: the active segment runs from waypoint k to k+1
  bool finished = false;                    ///< the last waypoint has been reached
  PathStatus status = PathStatus::kNoPath;  ///< state of the follower
};

/// Name of a PathStatus ("tracking", "off-path", "finished", "no-path", "invalid-pose").
const char* PathStatusName(PathStatus status);

/// The waypoints of `laps` passes along a course, turning round at each end: pass 1 is
/// p_0..p_N, pass 2 p_{N-1}..p_0, pass 3 p_1..p_N, ... (no waypoint repeated back to back, so
/// the follower turns on the spot at each end, see gate_vx_by_heading). An odd number of laps
/// ends at p_N, an even number back at p_0. Setup-time: throws std::invalid_argument for
/// laps < 1 or fewer than 2 waypoints, quoting the value.
std::vector<Vec2> LapWaypoints(const std::vector<Vec2>& waypoints_W, int laps);

/// Follows a polyline of waypoints in W (see the file comment for the equations).
class PathFollower {
 public:
  /// Builds the component from its configuration (setup; may allocate).
  explicit PathFollower(const PathFollowerConfig& config = {});

  /// Sets the waypoints p_0..p_N in W [m] and restarts at segment 0. Setup-time: throws
  /// std::invalid_argument for fewer than 2 waypoints, a non-finite waypoint or two equal
  /// consecutive waypoints (no direction).
  void SetPath(const std::vector<Vec2>& waypoints_W);

  /// Restarts the current path at segment 0.
  void Reset();

  /// One control tick: the command for the body at `pose`. Never throws, never allocates.
  PathCommand Update(const PlanarPose& pose);

  /// The configuration it was built with.
  const PathFollowerConfig& config() const { return config_; }
  /// Waypoints in W [m].
  const std::vector<Vec2>& waypoints() const { return waypoints_W_; }
  /// Active segment k.
  int segment() const { return segment_; }
  /// The last waypoint has been reached.
  bool finished() const { return finished_; }
  /// Number of non-finite poses rejected since construction.
  std::int64_t invalid_pose_count() const { return invalid_pose_count_; }

 private:
  PathCommand Finished(const Vec2& p_WB) const;

  PathFollowerConfig config_;
  std::vector<Vec2> waypoints_W_;
  int segment_ = 0;
  bool finished_ = false;
  std::int64_t invalid_pose_count_ = 0;
};

}  // namespace weaver::navigation
