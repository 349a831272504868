#pragma once
/// Keyframe sliding-window visual-inertial-leg odometry (module vio), solved with Ceres.
///
/// States per keyframe k: X_WI,k (PoseManifold), [v_WI, b_g, b_a]_k and the legs' velocity bias
/// b_L,k (when vio.estimator.leg_bias_walk > 0); landmarks: points p_WL in W, initialised by
/// stereo triangulation from the first observation with a disparity.
/// Factors (factors.h): stereo reprojection (left u, v and the right u when a disparity is
/// given) with a Huber loss in pixels; IMU preintegration between consecutive keyframes with the
/// bias random walk (Forster et al., TRO 2017); leg-kinematics velocity on each keyframe
/// (beyond OKVIS: the estimate survives the camera going blind), biased by b_L, which walks
/// between keyframes (VILENS, Wisth et al., T-RO 2023: vision learns what slipping feet add,
/// and a blind spell keeps the last estimate); a linear prior from the
/// marginalised past (Leutenegger et al., IJRR 2015), which at start is the Initialize prior.
///
/// Keyframe policy: every frame is a keyframe. At 5-10 Hz and up to 0.35 m/s the robot moves
/// 3.5-7 cm per frame; stereo gives depth without motion parallax, so a window of N frames
/// spans 0.5-1.5 s, the preintegration intervals stay short (first-order bias correction stays
/// accurate), and every leg velocity factor lands on a fresh keyframe. Standing still costs
/// nothing in accuracy (the IMU and leg factors hold the states together).
///
/// Window: a solve runs over at most `window` keyframes; after it the oldest is marginalised
/// when the window is full, together with every landmark it observes (marginalising those
/// landmarks with all their observations keeps the prior consistent and sparse in landmarks;
/// a track that lives on restarts as a new landmark at its next observation).

#include <ceres/ceres.h>

#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "weaver/vio/factors.h"
#include "weaver/vio/imu_preintegration.h"
#include "weaver/vio/marginalization.h"
#include "weaver/vio/vio_config.h"
#include "weaver/vio/vio_types.h"

namespace weaver::vio {

/// Result of AddFrame.
enum class EstimatorStatus {
  kOk,              ///< keyframe added and solved with vision
  kVisionLost,      ///< too few features: solved with IMU and legs only
  kNotInitialized,  ///< Initialize not called (or diverged since)
  kRejected,        ///< bad input (non-finite or non-increasing stamp, no IMU data)
  kDiverged,        ///< solve failed, the state left its bounds, or the window disagreed
                    ///< with the legs for vio.estimator.leg_disagreement_time; Initialize again
};

/// Counters every run reports.
struct EstimatorCounters {
  std::int64_t frames = 0;                ///< AddFrame calls
  std::int64_t keyframes = 0;             ///< keyframes added
  std::int64_t vision_lost_frames = 0;    ///< frames solved without vision
  std::int64_t rejected_frames = 0;       ///< frames rejected as bad input
  std::int64_t rejected_features = 0;     ///< features with non-finite values
  std::int64_t rejected_imu = 0;          ///< IMU samples rejected (non-finite, stamp order)
  std::int64_t rejected_legs = 0;         ///< leg velocities rejected (non-finite, sigma <= 0)
  std::int64_t leg_factors = 0;           ///< keyframes that got a leg velocity factor
  std::int64_t legs_unshifted = 0;        ///< of those, compared at the keyframe's instant
                                          ///< (a saturated IMU sample between the two)
  std::int64_t outlier_observations = 0;  ///< observations dropped after a solve
  std::int64_t marginalisations = 0;      ///< keyframes marginalised
  std::int64_t diverged = 0;              ///< divergences declared
  std::int64_t leg_disagreements = 0;     ///< of those, the window disagreeing with the legs
  int landmarks = 0;                      ///< landmarks in the last solve
  int observations = 0;                   ///< reprojection factors in the last solve
  int window_size = 0;                    ///< keyframes in the last solve
  int iterations = 0;                     ///< solver iterations in the last solve
  double solve_ms = 0.0;                  ///< wall time of the last AddFrame's solve [ms]
  double frame_ms = 0.0;                  ///< wall time of the last AddFrame [ms]
};

/// The estimator (see the file comment). Not thread-safe; no throw from the Add* calls.
class SlidingWindowEstimator {
 public:
  /// `rig`: stereo geometry; `config`: settings (not range-checked here; load it through
  /// the config reader).
  SlidingWindowEstimator(const StereoRig& rig, const EstimatorConfig& config);
  /// Starts at a known state of B (pose, velocity, biases at state_B.stamp); clears the window
  /// and the prior. Buffered IMU and leg samples are kept (stamps must keep increasing: to
  /// replay from an earlier time, construct a new estimator).
  void Initialize(const NavState& state_B);
  /// One IMU sample (stamps strictly increasing), before the frame it precedes.
  void AddImu(const ImuMeasurement& m);
  /// One leg-kinematics velocity (any rate up to the IMU's).
  void AddLegVelocity(const LegVelocity& v);
  /// Adds the frame as a keyframe, solves the window and marginalises the oldest keyframe when
  /// the window is full.
  EstimatorStatus AddFrame(const FrameFeatures& frame);

  /// State of B at the newest keyframe.
  const NavState& latest() const { return latest_; }
  /// The legs' velocity bias b_L in I (= B axes) at the newest keyframe [m/s]; zero without
  /// the bias state.
  Vec3 leg_bias() const;
  /// State of B at time t >= the newest keyframe: the newest keyframe propagated with the IMU
  /// samples since (held last sample beyond the newest one), for the control tick.
  NavState Propagate(double t) const;
  /// Counters.
  const EstimatorCounters& counters() const { return counters_; }
  /// Keyframes now held (at most config.window - 1 between frames, config.window in a solve).
  int num_keyframes() const { return static_cast<int>(keyframes_.size()); }
  /// Whether a prior from marginalisation (or Initialize) is present.
  bool has_prior() const { return prior_.factor != nullptr; }
  /// The current prior's Hessian J^T J (tangent coordinates of its blocks): for tests.
  Eigen::MatrixXd PriorHessian() const;
  /// Disables marginalisation: the oldest keyframe is dropped without a prior (for tests
  /// comparing the two).
  void set_drop_without_prior(bool drop) { drop_without_prior_ = drop; }

 private:
  struct Observation {
    std::int64_t keyframe = 0;  // keyframe sequence number
    std::unique_ptr<ceres::CostFunction> cost;
    bool outlier = false;
  };
  struct Landmark {
    std::array<double, 3> p_W{};
    std::vector<Observation> observations;
  };
  struct Keyframe {
    std::int64_t seq = 0;
    double stamp = 0.0;
    std::array<double, kPoseSize> pose{};             // X_WI: p, q (x, y, z, w)
    std::array<double, kSpeedBiasSize> speed_bias{};  // v_WI, b_g, b_a
    std::array<double, kLegBiasSize> leg_bias{};      // b_L (held at zero without the state)
    Vec3 omega_I = Vec3::Zero();                      // bias-corrected rate at the stamp [rad/s]
    std::unique_ptr<ceres::CostFunction> imu;         // from the previous keyframe (none first)
    std::unique_ptr<ceres::CostFunction> leg;         // leg velocity factor (optional)
    double leg_sigma = 0.0;                           // its std [m/s]
    std::unique_ptr<ceres::CostFunction> leg_walk;    // b_L from the previous keyframe
  };

  bool ValidFrame(const FrameFeatures& frame) const;
  Keyframe& CreateKeyframe(double stamp);
  void SetInitialPrior(Keyframe& kf);
  void AttachLegFactor(Keyframe& kf);
  void AttachLegBiasWalk(Keyframe& kf, bool vision);
  int AddObservations(const FrameFeatures& frame, Keyframe& kf);
  bool EvaluateObservation(const Observation& obs, const Landmark& lm, double* error_px);
  bool Solve(ceres::Solver::Summary* summary);
  double* PoseCopy(std::size_t k);       // keyframe k's pose in solve_params_
  double* SpeedBiasCopy(std::size_t k);  // keyframe k's speed and biases in solve_params_
  double* LegBiasCopy(std::size_t k);    // keyframe k's leg bias in solve_params_
  bool leg_bias_on() const { return config_.leg_bias_walk > 0.0; }
  // The leg factor's blocks (the bias block only with the bias state).
  std::vector<double*> LegFactorBlocks(double* pose, double* speed_bias, double* leg_bias) const;
  void AddKeyframeBlocks(ceres::Problem* problem, ceres::ParameterBlockOrdering* ordering);
  std::vector<std::pair<Landmark*, double*>> AddLandmarkBlocks(
      ceres::Problem* problem, ceres::ParameterBlockOrdering* ordering, int* num_observations);
  int RejectOutliers();
  void MarginalizeOldest();
  bool Diverged(const ceres::Solver::Summary& summary) const;
  bool LegsDisagree();  // updates the disagreement spell with the newest keyframe
  void UpdateLatest();
  void PruneBuffers();
  Keyframe* FindKeyframe(std::int64_t seq);
  std::int64_t KeyframeIndex(std::int64_t seq) const;  // position in keyframes_; -1 if absent
  bool LandmarkActive(const Landmark& lm) const;
  void IntegrateImu(double t0, double t1, ImuPreintegration* pre) const;
  Vec3 GyroAt(double t) const;
  bool SaturatedBetween(double t0, double t1) const;
  /// The std of a sample's error beyond its full scale, per axis (vio.estimator.clip_sigma).
  Vec3 ClipSigma(const Vec3& sample, double range) const;
  ImuState StateOf(const Keyframe& kf) const;
  NavState ToNavState(const ImuState& s, const Vec3& omega_I, double stamp) const;

  StereoRig rig_;
  EstimatorConfig config_;
  Vec3 p_BI_;
  StereoGeometry geometry_;
  PoseManifold pose_manifold_;
  ceres::HuberLoss huber_;
  std::unique_ptr<ceres::HuberLoss> leg_huber_;  ///< nullptr: squared loss on the leg factor
  bool initialized_ = false;
  bool drop_without_prior_ = false;
  NavState init_state_B_;
  NavState latest_;
  std::int64_t next_seq_ = 0;
  std::deque<Keyframe> keyframes_;
  std::unordered_map<std::uint64_t, Landmark> landmarks_;
  MarginalPrior prior_;
  std::vector<double> solve_params_;  // the solve's copies of the states (Solve)
  std::deque<ImuMeasurement> imu_;
  std::deque<LegVelocity> legs_;
  /// Stamp of the first keyframe of the present spell of disagreement with the legs; NaN when
  /// the newest keyframe with a leg factor agreed.
  double disagreeing_since_ = std::numeric_limits<double>::quiet_NaN();
  EstimatorCounters counters_;
};

}  // namespace weaver::vio
