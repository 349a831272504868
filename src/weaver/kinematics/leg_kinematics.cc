#include "weaver/kinematics/leg_kinematics.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

namespace weaver::kinematics {
namespace {

// Eigenvalues of the normal matrices below this fraction of the largest are treated as zero by
// the pseudo-inverses: singular values under 1e-6 of the largest carry no usable information
// from 12-bit servo encoders and current sensing, and dividing by them only amplifies noise.
constexpr double kRelativeEigenvalueFloor = 1e-12;

// Joint axes and joint positions of one leg in L, with the foot tip, for a joint vector.
struct Chain {
  std::array<Vec3, kJointsPerLeg> axis;
  std::array<Vec3, kJointsPerLeg> origin;
  Vec3 p_LF;
};

// Walks Rz(q1) Tx(coxa) Rx(q2) Tx(coxa_t) Ry(q3) Tx(femur) Ry(q4) Tx(tibia) Ry(q5) Tx(tarsus).
Chain ComputeChain(const model::LegGeometry& leg, const Vec5& q) {
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  Chain chain;
  // R12 = Rz(q1) Rx(q2): its columns are the coxa link direction, the pitch axis and the tilted
  // leg-plane normal "up".
  const Vec3 x12(c1, s1, 0.0);
  const Vec3 y12(-s1 * c2, c1 * c2, s2);
  const Vec3 z12(s1 * s2, -c1 * s2, c2);
  chain.axis[0] = Vec3::UnitZ();
  chain.origin[0] = Vec3::Zero();
  chain.axis[1] = x12;
  chain.origin[1] = leg.coxa * x12;
  chain.axis[2] = y12;
  chain.origin[2] = chain.origin[1] + leg.coxa_t * x12;
  chain.axis[3] = y12;
  chain.axis[4] = y12;
  // In the leg plane a link at cumulative pitch a points along x12 cos(a) - z12 sin(a).
  const double a3 = q[2], a4 = a3 + q[3], a5 = a4 + q[4];
  chain.origin[3] = chain.origin[2] + leg.femur * (std::cos(a3) * x12 - std::sin(a3) * z12);
  chain.origin[4] = chain.origin[3] + leg.tibia * (std::cos(a4) * x12 - std::sin(a4) * z12);
  chain.p_LF = chain.origin[4] + leg.tarsus * (std::cos(a5) * x12 - std::sin(a5) * z12);
  return chain;
}

// Solves A x = b for symmetric positive semi-definite A by the eigenvalue-truncated
// pseudo-inverse: exact when A is well conditioned, the minimum-norm least-squares solution
// when it is (numerically) singular. Fixed size, no heap.
template <int N>
Eigen::Matrix<double, N, 1> SolvePsd(const Eigen::Matrix<double, N, N>& A,
                                     const Eigen::Matrix<double, N, 1>& b) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(A);
  const auto& lambda = eig.eigenvalues();  // ascending
  const auto& V = eig.eigenvectors();
  const double floor = kRelativeEigenvalueFloor * std::max(lambda[N - 1], 0.0);
  Eigen::Matrix<double, N, 1> coeffs = V.transpose() * b;
  for (int i = 0; i < N; ++i) {
    coeffs[i] = (lambda[i] > floor && lambda[i] > 0.0) ? coeffs[i] / lambda[i] : 0.0;
  }
  return V * coeffs;
}

}  // namespace

Vec3 FootPosition(const model::LegGeometry& leg, const Vec5& q) {
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double a3 = q[2], a4 = a3 + q[3], a5 = a4 + q[4];
  // Foot in the leg plane: x along the coxa_t link, z along the tilted "up" (Ry turns x to -z).
  const double x = leg.coxa + leg.coxa_t + leg.femur * std::cos(a3) + leg.tibia * std::cos(a4) +
                   leg.tarsus * std::cos(a5);
  const double z =
      -(leg.femur * std::sin(a3) + leg.tibia * std::sin(a4) + leg.tarsus * std::sin(a5));
  // Rx(q2) maps (x, 0, z) to (x, -s2 z, c2 z); then Rz(q1).
  return Vec3(c1 * x + s1 * s2 * z, s1 * x - c1 * s2 * z, c2 * z);
}

Pose3 ForwardKinematics(const model::LegGeometry& leg, const Vec5& q) {
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double delta = q[2] + q[3] + q[4];
  const double cd = std::cos(delta), sd = std::sin(delta);
  Mat3 R_z;
  R_z << c1, -s1, 0.0, s1, c1, 0.0, 0.0, 0.0, 1.0;
  Mat3 R_x;
  R_x << 1.0, 0.0, 0.0, 0.0, c2, -s2, 0.0, s2, c2;
  Mat3 R_y;
  R_y << cd, 0.0, sd, 0.0, 1.0, 0.0, -sd, 0.0, cd;
  Pose3 X_LF = Pose3::Identity();
  X_LF.linear() = R_z * R_x * R_y;
  X_LF.translation() = FootPosition(leg, q);
  return X_LF;
}

Mat65 FootJacobian(const model::LegGeometry& leg, const Vec5& q, Vec3* p_LF) {
  const Chain chain = ComputeChain(leg, q);
  if (p_LF != nullptr) *p_LF = chain.p_LF;
  // Revolute joint i moves the tip with v = a_i x (p_LF - o_i) and turns it with omega = a_i.
  Mat65 J;
  for (int i = 0; i < kJointsPerLeg; ++i) {
    const auto k = static_cast<std::size_t>(i);
    J.block<3, 1>(0, i) = chain.axis[k].cross(chain.p_LF - chain.origin[k]);
    J.block<3, 1>(3, i) = chain.axis[k];
  }
  return J;
}

Vec5 TorquesFromWrench(const Mat65& J, const Vec6& wrench) { return J.transpose() * wrench; }

Vec6 WrenchFromTorques(const Mat65& J, const Vec5& tau) {
  // Equation (1) with the pseudo-inverse of J^T: w = J (J^T J)^+ tau.
  const Mat5 JtJ = J.transpose() * J;
  return J * SolvePsd<5>(JtJ, tau);
}

Vec3 FootForceFromTorques(const Mat65& J, const Vec5& tau) {
  // Least squares of tau = J_v^T f: f = (J_v J_v^T)^+ J_v tau. Away from singular poses (every
  // control tick, six times) a Cholesky solve gives the same f to rounding at a fraction of
  // the eigen-decomposition's cost; near one, the truncated pseudo-inverse.
  const Mat35 J_v = J.topRows<3>();
  const Mat3 JJt = J_v * J_v.transpose();
  const Vec3 rhs = J_v * tau;
  const Eigen::LLT<Mat3> llt(JJt);
  if (llt.info() == Eigen::Success) {
    // For 3x3 positive definite A, lambda_max <= trace and lambda_min >= det / trace^2, so
    // det / trace^3 bounds lambda_min / lambda_max from below. Demanding it clear the
    // truncation floor by six orders of magnitude keeps this path far from where the
    // pseudo-inverse would drop an eigenvalue (so both give the exact solution).
    const double pivots = llt.matrixLLT().diagonal().prod();
    const double trace = JJt.trace();
    if (pivots * pivots > 1e6 * kRelativeEigenvalueFloor * trace * trace * trace) {
      return llt.solve(rhs);
    }
  }
  return SolvePsd<3>(JJt, rhs);
}

Vec6 TwistFromJointRates(const Mat65& J, const Vec5& qdot) { return J * qdot; }

Manipulability ComputeManipulability(const Mat65& J) {
  // The left singular vectors of J_v are the eigenvectors of J_v J_v^T and sigma_i^2 its
  // eigenvalues; the 3x3 self-adjoint solve is cheaper than an SVD of the 3x5 block.
  const Mat35 J_v = J.topRows<3>();
  const Mat3 JJt = J_v * J_v.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(JJt);
  Manipulability m;
  for (int i = 0; i < 3; ++i) {
    // Eigen sorts ascending; we store sigma_1 >= sigma_2 >= sigma_3.
    m.singular_values[i] = std::sqrt(std::max(eig.eigenvalues()[2 - i], 0.0));
    m.axes.col(i) = eig.eigenvectors().col(2 - i);
  }
  // Deterministic signs: the largest component of the first two axes is positive, and the
  // third completes a right-handed frame.
  for (int i = 0; i < 2; ++i) {
    Eigen::Index k = 0;
    m.axes.col(i).cwiseAbs().maxCoeff(&k);
    if (m.axes(k, i) < 0.0) m.axes.col(i) = -m.axes.col(i);
  }
  m.axes.col(2) = m.axes.col(0).cross(m.axes.col(1));
  m.volume = 4.0 / 3.0 * kPi * m.singular_values.prod();
  return m;
}

FootOrientation FootOrientationOf(const Vec5& q) {
  FootOrientation orientation;
  orientation.delta = q[2] + q[3] + q[4];
  orientation.beta = q[1];
  return orientation;
}

bool WithinLimits(const model::LegGeometry& leg, const Vec5& q) {
  for (int i = 0; i < kJointsPerLeg; ++i) {
    const model::JointLimit& limit = leg.limits[static_cast<std::size_t>(i)];
    if (!(q[i] >= limit.min && q[i] <= limit.max)) return false;
  }
  return true;
}

}  // namespace weaver::kinematics
