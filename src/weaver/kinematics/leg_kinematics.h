#pragma once
/// Kinematics of Weaver's five-joint leg (paper sec 3.2): forward kinematics, the 6x5
/// Jacobian J_e, the static wrench map (1) and its dual twist map, manipulability (2) and
/// force/velocity ellipsoids, closed-form inverse kinematics for a foot position plus the
/// orientation angles (delta, beta), and the orientation that aligns the force ellipsoid with
/// gravity. Joint conventions: see LegGeometry in weaver/model/robot_model.h.
///
/// All functions are allocation-free and never throw.

#include <array>
#include <optional>
#include <span>

#include "weaver/common/types.h"
#include "weaver/model/robot_model.h"

namespace weaver::kinematics {

/// Foot orientation angles of the IK (sec 3.2):
///   beta  = rotation of the leg plane about the coxa link (equals the coxa_t joint angle),
///   delta = pitch of the tarsus link within the leg plane, measured downwards from the coxa
///           link direction (equals q_femur + q_tibia + q_tarsus).
/// delta = pi/2, beta = 0 points the tarsus straight down on flat ground.
struct FootOrientation {
  double delta = kPi / 2;  ///< [rad]
  double beta = 0.0;       ///< [rad]
};

/// Foot tip pose X_LF in the leg frame (x_F along the tarsus towards the tip).
Pose3 ForwardKinematics(const model::LegGeometry& leg, const Vec5& q);

/// Foot tip position p_LF in the leg frame.
Vec3 FootPosition(const model::LegGeometry& leg, const Vec5& q);

/// Geometric Jacobian J_e in L: rows [v_LF; omega_LF], columns joints coxa..tarsus. With
/// `p_LF`, also the foot tip position it was built at (the same as FootPosition, computed on the
/// way, so the control tick's state estimation evaluates the chain once per leg).
Mat65 FootJacobian(const model::LegGeometry& leg, const Vec5& q, Vec3* p_LF = nullptr);

/// Joint torques from a foot wrench [f; m] (N, N m) in L: tau = J_e^T w.
Vec5 TorquesFromWrench(const Mat65& J, const Vec6& wrench);

/// Equation (1): foot wrench from joint torques. J_e^T is 5x6, so (J_e^T)^-1 is read as the
/// Moore-Penrose pseudo-inverse J_e (J_e^T J_e)^-1: the minimum-norm wrench that produces tau
/// (exact: TorquesFromWrench(J, WrenchFromTorques(J, tau)) == tau when J has full rank).
Vec6 WrenchFromTorques(const Mat65& J, const Vec5& tau);

/// Foot force [N] in L from joint torques for a point contact (m_e = 0): least-squares solution
/// of tau = J_v^T f. This is what the impedance controller and Algorithm 1 use.
Vec3 FootForceFromTorques(const Mat65& J, const Vec5& tau);

/// Foot twist [v; omega] in L from joint rates: J_e qdot.
Vec6 TwistFromJointRates(const Mat65& J, const Vec5& qdot);

/// Velocity and force ellipsoids of the linear part J_v (3x5) of the Jacobian.
struct Manipulability {
  double volume = 0.0;                  ///< Equation (2): 4/3 pi sigma1 sigma2 sigma3 [m^3/s^3]
  Vec3 singular_values = Vec3::Zero();  ///< sigma_1 >= sigma_2 >= sigma_3 of J_v
  Mat3 axes = Mat3::Identity();         ///< columns: principal directions (left singular vectors)
  /// Direction (unit, in L) in which the leg generates force most easily: the velocity
  /// ellipsoid's shortest axis (sigma_3), the force ellipsoid's longest.
  Vec3 strongest_force_axis() const { return axes.col(2); }
};
/// Singular values and directions of J_v (the top three rows of J, [m/rad]) and the ellipsoid
/// volume of equation (2). axes is a right-handed rotation; signs are deterministic.
Manipulability ComputeManipulability(const Mat65& J);

/// Outcome of SolveLegIk. kOutOfReach takes precedence over kClamped.
enum class IkStatus {
  kReached,  ///< exact solution within joint limits
  kClamped,  ///< solution existed but joints were clamped to their limits
  /// target outside the chain's workspace for this orientation (wrist beyond femur + tibia or
  /// inside |femur - tibia|, foot behind the coxa axis, or |cos(beta)| ~ 0); the nearest
  /// reachable pose was returned
  kOutOfReach,
};

/// Result of SolveLegIk. `q` is always finite and within limits.
struct IkResult {
  /// joint angles coxa..tarsus [rad]
  Vec5 q = Vec5::Zero();
  IkStatus status = IkStatus::kReached;  ///< outcome of the solve
};

/// Closed-form IK: joint angles placing the foot tip at p_LF with orientation `orientation`.
/// Uses the knee-up branch (tibia joint >= 0). Never throws.
IkResult SolveLegIk(const model::LegGeometry& leg, const Vec3& p_LF,
                    const FootOrientation& orientation);

/// The (delta, beta) for which the strongest force axis at foot position p_LF is best aligned
/// with `gravity_L` (any nonzero vector, in L). Used by the inclination controller (sec 4.2.3).
///
/// Maximises |strongest_force_axis(q(delta, beta)) . g_hat| over the orientations whose IK is
/// kReached (exact, within limits): a coarse grid over delta in [0, pi] and beta within the
/// coxa_t limits, then a shrinking pattern search from the best grid point. Deterministic.
/// If no orientation on the grid reaches p_LF, returns the default FootOrientation{} with beta
/// clamped to the coxa_t limits.
FootOrientation AlignForceEllipsoid(const model::LegGeometry& leg, const Vec3& p_LF,
                                    const Vec3& gravity_L);

/// AlignForceEllipsoid for one fixed foot position, split so that it can run inside a control
/// tick: the coarse grid's IK and force axes do not depend on gravity and are computed once at
/// construction; Start() scores them against a gravity direction (cheap), and Step() runs the
/// pattern search a bounded number of objective evaluations at a time. The result equals
/// AlignForceEllipsoid(leg, p_LF, gravity_L) exactly (same evaluations in the same order).
/// Start() and Step() allocate nothing and never throw.
class ForceEllipsoidAligner {
 public:
  /// Grid points of the coarse scan (delta x beta).
  static constexpr int kGridDelta = 25;
  /// grid points over the coxa_t limits
  static constexpr int kGridBeta = 9;

  /// Most extra foot positions an aligner can be asked to reach as well.
  static constexpr int kMaxAlsoReach = 8;

  /// Precomputes the grid at foot position p_LF in L [m] (setup, ~0.1 ms). `also_reach`: up to
  /// kMaxAlsoReach more foot positions in L (the corners of the stance workspace) that every
  /// admissible orientation must reach exactly too, so that the result stays reachable while
  /// the foot moves through its stroke; more are ignored.
  ForceEllipsoidAligner(const model::LegGeometry& leg, const Vec3& p_LF,
                        std::span<const Vec3> also_reach = {});

  /// Begins a search for `gravity_L` (any nonzero vector in L); scores the precomputed grid.
  void Start(const Vec3& gravity_L);
  /// Runs at most `max_evaluations` (>= 1) objective evaluations of the pattern search. Returns
  /// true once the search has finished (then result() holds the alignment).
  bool Step(int max_evaluations);
  /// Start then Step until done: the full, blocking alignment.
  FootOrientation Solve(const Vec3& gravity_L);

  /// True when no search is pending.
  bool done() const { return done_; }
  /// Objective evaluations of the pattern search since the last Start().
  int evaluations() const { return evaluations_; }
  /// The alignment of the last finished search (the default orientation before any).
  const FootOrientation& result() const { return result_; }
  /// Foot position in L the aligner was built for [m].
  const Vec3& p_LF() const { return p_LF_; }

 private:
  // Score of an orientation: |strongest axis . g_hat|, or -1 when it misses p_LF or any of the
  // also-reach positions.
  double Score(const FootOrientation& o) const;
  bool ReachesAll(const FootOrientation& o) const;

  model::LegGeometry leg_;
  Vec3 p_LF_ = Vec3::Zero();
  std::array<Vec3, kMaxAlsoReach> also_reach_{};
  int num_also_reach_ = 0;
  /// Strongest force axis at each grid point (unit, in L); zero where the IK is not exact.
  std::array<Vec3, kGridDelta * kGridBeta> grid_axis_{};
  std::array<bool, kGridDelta * kGridBeta> grid_valid_{};
  // Pattern search state.
  Vec3 g_hat_ = Vec3::Zero();
  FootOrientation best_;
  double best_score_ = -1.0;
  double h_delta_ = 0.0;
  double h_beta_ = 0.0;
  int iteration_ = 0;
  int candidate_ = 0;          ///< next of the four compass candidates to evaluate
  int best_k_ = -1;            ///< best improving candidate of this iteration so far
  double best_k_score_ = 0.0;  ///< its score
  FootOrientation candidates_[4];
  int evaluations_ = 0;
  bool done_ = true;
  FootOrientation result_;
};

/// The IK orientation parameters of a joint vector: beta = q_coxa_t, delta = q_femur + q_tibia +
/// q_tarsus [rad]. SolveLegIk(leg, FootPosition(leg, q), FootOrientationOf(q)) recovers q on the
/// knee-up branch.
FootOrientation FootOrientationOf(const Vec5& q);

/// True when every joint of q [rad] lies within the leg's limits (inclusive).
bool WithinLimits(const model::LegGeometry& leg, const Vec5& q);

/// Joint angles [rad] of the nominal stance of `leg`: SolveLegIk at model.p_LF_stance(leg) with
/// the default orientation (tarsus vertical, beta = 0).
Vec5 StanceJointAngles(const model::RobotModel& model, LegId leg);

/// Joint goals of the sitting pose (JointIndex order): the IK of the nominal footholds of
/// `robot` with the body origin `sit_height` [m] above the foot tips and the tarsus vertical,
/// so that the feet stay where they stand and the body comes straight down. nullopt when a
/// foothold is out of reach or beyond a joint limit at that height.
std::optional<std::array<double, kNumJoints>> SittingGoals(const model::RobotConfig& robot,
                                                           double sit_height);

}  // namespace weaver::kinematics
