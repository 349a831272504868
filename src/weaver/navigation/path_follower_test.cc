#include "weaver/navigation/path_follower.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "weaver/common/angles.h"

namespace weaver::navigation {
namespace {

// Control period of the kinematic body [s]; 100 Hz like the IMU.
constexpr double kDt = 0.01;
// Converged cross-track error [m]: ~1 % of the smallest initial offset used below.
constexpr double kConvergedE = 0.005;
// Converged heading error [rad] (about 1 degree).
constexpr double kConvergedYaw = 0.02;
// Closed-form expectations evaluated in double.
constexpr double kTol = 1e-12;

/// An omnidirectional point body that integrates body-frame velocity commands in the plane.
struct KinematicBody {
  PlanarPose pose;
  void Step(const PathCommand& c) {
    const double cy = std::cos(pose.yaw);
    const double sy = std::sin(pose.yaw);
    pose.p_WB += kDt * Vec2(cy * c.v_x - sy * c.v_y, sy * c.v_x + cy * c.v_y);
    pose.yaw = WrapToPi(pose.yaw + kDt * c.yaw_rate);
  }
};

/// Runs the follower for at most `seconds`; stops early when finished.
std::vector<PathCommand> Drive(PathFollower& follower, KinematicBody& body, double seconds) {
  std::vector<PathCommand> trace;
  const int steps = static_cast<int>(seconds / kDt);
  for (int i = 0; i < steps; ++i) {
    const PathCommand c = follower.Update(body.pose);
    trace.push_back(c);
    if (c.finished) break;
    body.Step(c);
  }
  return trace;
}

PathFollower StraightFollower(const Vec2& from, const Vec2& to) {
  PathFollower follower;
  follower.SetPath({from, to});
  return follower;
}

TEST(PathFollowerTest, HandCheckedCommand) {
  PathFollower follower = StraightFollower({0.0, 0.0}, {10.0, 0.0});
  PlanarPose pose;
  pose.p_WB = {1.0, 0.5};
  // e = 0.5 (left), d = sqrt(1 - 0.25), course = -atan(0.5 / d) = -pi/6, s = 9.
  const PathCommand c = follower.Update(pose);
  const double d = std::sqrt(0.75);
  EXPECT_EQ(c.status, PathStatus::kTracking);
  EXPECT_NEAR(c.e, 0.5, kTol);
  EXPECT_NEAR(c.s, 9.0, kTol);
  EXPECT_NEAR(c.course, -kPi / 6.0, kTol);
  EXPECT_NEAR(c.v_x, 0.35 * 9.0 / std::sqrt(81.0 + d * d) * std::cos(kPi / 6.0), kTol);
  // Aligned (a_e = 0): full sideways weight, V_y,max = 0.035, toward the path (right).
  EXPECT_NEAR(c.v_y, -0.035 * 0.5, kTol);
  // K_rot * (-pi/6) = -0.52 saturates at yaw_rate_max = 0.5.
  EXPECT_NEAR(c.yaw_rate, -0.5, kTol);
}

TEST(PathFollowerTest, ConvergesFromLateralOffsets) {
  for (double offset : {0.3, -0.3}) {
    PathFollower follower = StraightFollower({0.0, 0.0}, {30.0, 0.0});
    KinematicBody body;
    body.pose.p_WB = {0.0, offset};
    const std::vector<PathCommand> trace = Drive(follower, body, 40.0);
    // Never pushed further away than where it started (small allowance for the heading lag).
    for (const PathCommand& c : trace) EXPECT_LE(std::abs(c.e), std::abs(offset) + 1e-3);
    EXPECT_LT(std::abs(trace.back().e), kConvergedE) << offset;
    EXPECT_LT(std::abs(body.pose.yaw), kConvergedYaw) << offset;
    EXPECT_FALSE(trace.back().finished);
  }
}

TEST(PathFollowerTest, ConvergesFromHeadingOffsetsIncludingNearTheWrap) {
  for (double yaw_deg : {90.0, -90.0, 170.0, -170.0}) {
    PathFollower follower = StraightFollower({0.0, 0.0}, {30.0, 0.0});
    KinematicBody body;
    body.pose.yaw = DegToRad(yaw_deg);
    const std::vector<PathCommand> trace = Drive(follower, body, 40.0);
    // Turns the short way round: the first command's sign opposes the initial heading.
    EXPECT_LT(trace.front().yaw_rate * yaw_deg, 0.0) << yaw_deg;
    // Facing away it does not walk off (heading gate).
    EXPECT_NEAR(trace.front().v_x,
                std::max(0.0, 0.35 * std::cos(DegToRad(yaw_deg))) * 30.0 / std::sqrt(900.0 + 1.0),
                1e-9);
    EXPECT_LT(std::abs(trace.back().e), kConvergedE) << yaw_deg;
    EXPECT_LT(std::abs(body.pose.yaw), kConvergedYaw) << yaw_deg;
  }
}

TEST(PathFollowerTest, WrapsAtPiOnAPathAlongMinusX) {
  // Path along -x: a_k = pi. Heading -3.1 rad is 0.04 rad from pi, across the wrap.
  for (double offset : {0.3, -0.3}) {
    PathFollower follower = StraightFollower({0.0, 0.0}, {-30.0, 0.0});
    KinematicBody body;
    body.pose.p_WB = {0.0, offset};
    body.pose.yaw = -3.1;
    const std::vector<PathCommand> trace = Drive(follower, body, 40.0);
    for (const PathCommand& c : trace) {
      // A heading error near 2 pi would command a full-speed turn; it must stay small.
      EXPECT_LT(std::abs(c.yaw_rate), 0.4) << offset;
      EXPECT_GT(c.v_x, 0.0);
    }
    EXPECT_LT(std::abs(trace.back().e), kConvergedE) << offset;
    EXPECT_LT(std::abs(WrapToPi(body.pose.yaw - kPi)), kConvergedYaw) << offset;
    EXPECT_LT(body.pose.p_WB.x(), -5.0);
  }
}

TEST(PathFollowerTest, SwitchesWaypointsAndFinishes) {
  PathFollower follower;
  const std::vector<Vec2> path = {{0.0, 0.0}, {4.0, 0.0}, {4.0, 4.0}};
  follower.SetPath(path);
  KinematicBody body;
  const std::vector<PathCommand> trace = Drive(follower, body, 120.0);
  ASSERT_FALSE(trace.empty());
  ASSERT_TRUE(trace.back().finished);
  EXPECT_EQ(trace.back().status, PathStatus::kFinished);
  EXPECT_EQ(trace.back().segment, 1);
  EXPECT_LE(trace.back().s, 0.05);
  EXPECT_LT(std::abs(trace.back().e), kConvergedE);
  // Segment index never decreases and changes exactly once, inside R_next of waypoint 1.
  int switches = 0;
  Vec2 p = Vec2::Zero();
  KinematicBody replay;
  for (std::size_t i = 1; i < trace.size(); ++i) {
    replay.Step(trace[i - 1]);
    EXPECT_GE(trace[i].segment, trace[i - 1].segment);
    if (trace[i].segment != trace[i - 1].segment) {
      ++switches;
      p = replay.pose.p_WB;
    }
  }
  EXPECT_EQ(switches, 1);
  EXPECT_LE((p - path[1]).norm(), 0.5 + 1e-9);
  // Stopped at the last waypoint: within the goal tolerance along track, on the path.
  EXPECT_NEAR(body.pose.p_WB.y(), 4.0, 0.05 + 1e-9);
  EXPECT_NEAR(body.pose.p_WB.x(), 4.0, 0.05);
  // Finished stays finished, with a zero command.
  const PathCommand after = follower.Update(body.pose);
  EXPECT_TRUE(after.finished);
  EXPECT_EQ(after.v_x, 0.0);
  EXPECT_EQ(after.v_y, 0.0);
  EXPECT_EQ(after.yaw_rate, 0.0);
}

TEST(PathFollowerTest, PassingAWaypointOutsideRNextStillSwitches) {
  PathFollower follower;
  follower.SetPath({{0.0, 0.0}, {4.0, 0.0}, {8.0, 0.0}});
  PlanarPose pose;
  // Beyond waypoint 1 (s < 0) but 0.8 m beside it, outside R_next = 0.5.
  pose.p_WB = {4.1, 0.8};
  const PathCommand c = follower.Update(pose);
  EXPECT_EQ(c.segment, 1);
  EXPECT_NEAR(c.s, 3.9, kTol);
}

TEST(PathFollowerTest, RampsDownTowardTheFinalWaypoint) {
  PathFollower follower = StraightFollower({0.0, 0.0}, {3.0, 0.0});
  KinematicBody body;
  const std::vector<PathCommand> trace = Drive(follower, body, 120.0);
  ASSERT_TRUE(trace.back().finished);
  double last_v = std::numeric_limits<double>::infinity();
  bool checked_near = false;
  for (const PathCommand& c : trace) {
    if (c.finished) break;
    // On the path V_x = V_x,max s / sqrt(s^2 + R^2): strictly decreasing as s shrinks.
    EXPECT_LE(c.v_x, last_v + 1e-12);
    last_v = c.v_x;
    if (c.s < 0.1 && !checked_near) {
      EXPECT_LT(c.v_x, 0.1 * 0.35);
      checked_near = true;
    }
  }
  EXPECT_TRUE(checked_near);
  EXPECT_GT(body.pose.p_WB.x(), 3.0 - 0.05 - 1e-9);
  EXPECT_LT(body.pose.p_WB.x(), 3.0);
}

TEST(PathFollowerTest, FarFromThePathSteersStraightBack) {
  for (double offset : {2.5, -2.5}) {
    PathFollower follower = StraightFollower({0.0, 0.0}, {40.0, 0.0});
    KinematicBody body;
    body.pose.p_WB = {0.0, offset};
    const PathCommand first = follower.Update(body.pose);
    EXPECT_EQ(first.status, PathStatus::kOffPath);
    EXPECT_NEAR(first.course, -std::copysign(kPi / 2.0, offset), kTol);
    EXPECT_EQ(first.v_y, 0.0);
    // Facing along the path, 90 degrees off the course: the heading gate stops V_x.
    EXPECT_NEAR(first.v_x, 0.0, 1e-12);
    const std::vector<PathCommand> trace = Drive(follower, body, 60.0);
    bool reached = false;
    for (const PathCommand& c : trace) reached = reached || c.status == PathStatus::kTracking;
    EXPECT_TRUE(reached);
    EXPECT_EQ(trace.back().status, PathStatus::kTracking);
    EXPECT_LT(std::abs(trace.back().e), kConvergedE) << offset;
  }
}

TEST(PathFollowerTest, RejectsBadPathsAndPoses) {
  PathFollower follower;
  EXPECT_EQ(follower.Update(PlanarPose{}).status, PathStatus::kNoPath);
  try {
    follower.SetPath({{1.0, 2.0}});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("got 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(follower.SetPath({{0.0, 0.0}, {1.0, 1.0}, {1.0, 1.0}}), std::invalid_argument);
  EXPECT_THROW(follower.SetPath({{0.0, 0.0}, {std::nan(""), 1.0}}), std::invalid_argument);
  follower.SetPath({{0.0, 0.0}, {5.0, 0.0}});
  PlanarPose bad;
  bad.yaw = std::numeric_limits<double>::infinity();
  const PathCommand c = follower.Update(bad);
  EXPECT_EQ(c.status, PathStatus::kInvalidPose);
  EXPECT_EQ(c.v_x, 0.0);
  EXPECT_EQ(follower.invalid_pose_count(), 1);
  EXPECT_EQ(std::string(PathStatusName(PathStatus::kOffPath)), "off-path");
}

struct Root {
  PathFollowerConfig path_follower;
  template <class V>
  void VisitFields(V& v) {
    v.Section("path_follower", path_follower, "path follower (sec 4.1.2)");
  }
};

TEST(PathFollowerConfigTest, PrintsAndLoadsBackAndChecksGoalTolerance) {
  Root root;
  root.path_follower.k_rot = 0.75;
  const Root loaded = LoadConfigText<Root>(ConfigToYaml(root), "pf.yaml");
  EXPECT_EQ(loaded.path_follower.k_rot, 0.75);
  EXPECT_EQ(loaded.path_follower.v_x_max, 0.35);
  root.path_follower.goal_tolerance = 2.0;
  try {
    LoadConfigText<Root>(ConfigToYaml(root), "pf.yaml");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("path_follower.goal_tolerance"), std::string::npos);
  }
}

TEST(LapWaypointsTest, TurnsRoundAtEachEndWithoutRepeatingAWaypoint) {
  const std::vector<Vec2> course = {{0.0, 0.0}, {1.0, 0.0}, {2.0, 1.0}};
  EXPECT_EQ(LapWaypoints(course, 1), course);
  const std::vector<Vec2> three = LapWaypoints(course, 3);
  const std::vector<Vec2> expected = {{0.0, 0.0}, {1.0, 0.0}, {2.0, 1.0}, {1.0, 0.0},
                                      {0.0, 0.0}, {1.0, 0.0}, {2.0, 1.0}};
  EXPECT_EQ(three, expected);
  // An even number of laps ends back at the start; the follower accepts the path.
  EXPECT_EQ(LapWaypoints(course, 4).back(), course.front());
  PathFollower follower;
  EXPECT_NO_THROW(follower.SetPath(LapWaypoints({{0.0, 0.0}, {9.2, 0.0}}, 5)));
}

TEST(LapWaypointsTest, RejectsBadInputQuotingIt) {
  try {
    LapWaypoints({{0.0, 0.0}, {1.0, 0.0}}, 0);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("laps 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LapWaypoints({{0.0, 0.0}}, 2), std::invalid_argument);
}

}  // namespace
}  // namespace weaver::navigation
