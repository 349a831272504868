#pragma once
/// Linear-algebra types used across Weaver (Eigen, fixed size, no heap).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace weaver {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec5 = Eigen::Matrix<double, 5, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
/// Foot Jacobian: rows [v; omega] of the foot tip, columns the five leg joints.
using Mat65 = Eigen::Matrix<double, 6, 5>;
using Mat35 = Eigen::Matrix<double, 3, 5>;
/// Rigid transform X_AB (pose of frame B in frame A).
using Pose3 = Eigen::Isometry3d;

/// Standard gravity [m/s^2].
inline constexpr double kGravity = 9.81;
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace weaver
