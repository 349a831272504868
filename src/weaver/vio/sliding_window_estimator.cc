#include "weaver/vio/sliding_window_estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "weaver/vio/so3.h"

namespace weaver::vio {
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool Finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

SlidingWindowEstimator::SlidingWindowEstimator(const StereoRig& rig, const EstimatorConfig& config)
    : rig_(rig),
      config_(config),
      p_BI_(config.p_BI[0], config.p_BI[1], config.p_BI[2]),
      geometry_(MakeStereoGeometry(rig, p_BI_)),
      huber_(config.huber_px / config.pixel_sigma),
      leg_huber_(config.leg_huber > 0.0 ? std::make_unique<ceres::HuberLoss>(config.leg_huber)
                                        : nullptr) {}

void SlidingWindowEstimator::Initialize(const NavState& state_B) {
  keyframes_.clear();
  landmarks_.clear();
  prior_ = {};
  disagreeing_since_ = std::numeric_limits<double>::quiet_NaN();
  init_state_B_ = state_B;
  init_state_B_.q_WB.normalize();
  latest_ = init_state_B_;
  initialized_ = true;
  // Samples older than the start are not needed (keep the one that holds at the start).
  while (imu_.size() >= 2 && imu_[1].stamp <= state_B.stamp) imu_.pop_front();
}

void SlidingWindowEstimator::AddImu(const ImuMeasurement& m) {
  const bool ordered = imu_.empty() || m.stamp > imu_.back().stamp;
  if (!std::isfinite(m.stamp) || !Finite(m.omega_I) || !Finite(m.f_I) || !ordered) {
    ++counters_.rejected_imu;
    return;
  }
  imu_.push_back(m);
}

void SlidingWindowEstimator::AddLegVelocity(const LegVelocity& v) {
  if (!std::isfinite(v.stamp) || !Finite(v.v_WB_B) || !(v.sigma > 0.0) || !std::isfinite(v.sigma)) {
    ++counters_.rejected_legs;
    return;
  }
  legs_.push_back(v);
}

EstimatorStatus SlidingWindowEstimator::AddFrame(const FrameFeatures& frame) {
  const auto t_start = std::chrono::steady_clock::now();
  ++counters_.frames;
  if (!initialized_) return EstimatorStatus::kNotInitialized;
  if (!ValidFrame(frame)) {
    ++counters_.rejected_frames;
    return EstimatorStatus::kRejected;
  }
  Keyframe& kf = CreateKeyframe(frame.stamp);
  AttachLegFactor(kf);
  const bool vision = AddObservations(frame, kf) >= config_.min_tracked;
  if (!vision) ++counters_.vision_lost_frames;
  AttachLegBiasWalk(kf, vision);

  const auto t_solve = std::chrono::steady_clock::now();
  ceres::Solver::Summary summary;
  const bool solved = Solve(&summary);
  counters_.solve_ms = MillisecondsSince(t_solve);
  const bool disagree = solved && LegsDisagree();
  if (!solved || Diverged(summary) || disagree) {
    ++counters_.diverged;
    counters_.leg_disagreements += disagree ? 1 : 0;
    initialized_ = false;
    return EstimatorStatus::kDiverged;
  }
  counters_.outlier_observations += RejectOutliers();
  if (num_keyframes() >= config_.window) MarginalizeOldest();
  UpdateLatest();
  PruneBuffers();
  counters_.frame_ms = MillisecondsSince(t_start);
  return vision ? EstimatorStatus::kOk : EstimatorStatus::kVisionLost;
}

bool SlidingWindowEstimator::ValidFrame(const FrameFeatures& frame) const {
  if (!std::isfinite(frame.stamp) || imu_.empty()) return false;
  const double last = keyframes_.empty() ? init_state_B_.stamp : keyframes_.back().stamp;
  return keyframes_.empty() ? frame.stamp >= last : frame.stamp > last;
}

ImuState SlidingWindowEstimator::StateOf(const Keyframe& kf) const {
  ImuState s;
  s.p_WI = Vec3(kf.pose[0], kf.pose[1], kf.pose[2]);
  s.R_WI = Eigen::Quaterniond(kf.pose[6], kf.pose[3], kf.pose[4], kf.pose[5]).toRotationMatrix();
  s.v_WI = Vec3(kf.speed_bias[0], kf.speed_bias[1], kf.speed_bias[2]);
  s.gyro_bias = Vec3(kf.speed_bias[3], kf.speed_bias[4], kf.speed_bias[5]);
  s.accel_bias = Vec3(kf.speed_bias[6], kf.speed_bias[7], kf.speed_bias[8]);
  return s;
}

NavState SlidingWindowEstimator::ToNavState(const ImuState& s, const Vec3& omega_I,
                                            double stamp) const {
  // X_WB = X_WI X_BI^-1 (X_BI a translation p_BI): p_WB = p_WI - R_WI p_BI, and the point B
  // moves with v_WB = v_WI - R_WI (omega_I x p_BI).
  NavState out;
  out.stamp = stamp;
  out.q_WB = Eigen::Quaterniond(s.R_WI).normalized();
  out.p_WB = s.p_WI - s.R_WI * p_BI_;
  out.v_WB = s.v_WI - s.R_WI * omega_I.cross(p_BI_);
  out.gyro_bias = s.gyro_bias;
  out.accel_bias = s.accel_bias;
  return out;
}

SlidingWindowEstimator::Keyframe& SlidingWindowEstimator::CreateKeyframe(double stamp) {
  ImuState s;
  std::unique_ptr<ceres::CostFunction> imu_factor;
  if (keyframes_.empty()) {
    // Start state of I from the given state of B (inverse of ToNavState).
    const NavState& b = init_state_B_;
    const Vec3 omega0 = GyroAt(b.stamp) - b.gyro_bias;
    ImuState s0;
    s0.R_WI = b.q_WB.toRotationMatrix();
    s0.p_WI = b.p_WB + s0.R_WI * p_BI_;
    s0.v_WI = b.v_WB + s0.R_WI * omega0.cross(p_BI_);
    s0.gyro_bias = b.gyro_bias;
    s0.accel_bias = b.accel_bias;
    ImuPreintegration pre(config_.imu, b.gyro_bias, b.accel_bias);
    IntegrateImu(b.stamp, stamp, &pre);
    s = pre.Predict(s0);
  } else {
    const Keyframe& prev = keyframes_.back();
    const ImuState s_prev = StateOf(prev);
    ImuPreintegration pre(config_.imu, s_prev.gyro_bias, s_prev.accel_bias);
    IntegrateImu(prev.stamp, stamp, &pre);
    s = pre.Predict(s_prev);
    imu_factor.reset(ImuFactor::Create(pre));
  }
  const std::array<double, kLegBiasSize> leg_bias =
      keyframes_.empty() ? std::array<double, kLegBiasSize>{} : keyframes_.back().leg_bias;
  Keyframe& kf = keyframes_.emplace_back();
  kf.seq = next_seq_++;
  kf.stamp = stamp;
  const Eigen::Quaterniond q(s.R_WI);
  kf.pose = {s.p_WI.x(), s.p_WI.y(), s.p_WI.z(), q.x(), q.y(), q.z(), q.w()};
  kf.speed_bias = {s.v_WI.x(),       s.v_WI.y(),       s.v_WI.z(),
                   s.gyro_bias.x(),  s.gyro_bias.y(),  s.gyro_bias.z(),
                   s.accel_bias.x(), s.accel_bias.y(), s.accel_bias.z()};
  kf.omega_I = GyroAt(stamp) - s.gyro_bias;
  kf.leg_bias = leg_bias;
  kf.imu = std::move(imu_factor);
  ++counters_.keyframes;
  if (kf.seq == 0) SetInitialPrior(kf);
  return kf;
}

// The given state with the configured stds (r0 = 0 at x0), and b_L = 0 when it is a state.
void SlidingWindowEstimator::SetInitialPrior(Keyframe& kf) {
  const int n = 15 + (leg_bias_on() ? kLegBiasSize : 0);
  Eigen::VectorXd sigma(n);
  sigma.head<15>() << Vec3::Constant(config_.init_position_sigma),
      Vec3::Constant(config_.init_rotation_sigma), Vec3::Constant(config_.init_velocity_sigma),
      Vec3::Constant(config_.init_gyro_bias_sigma), Vec3::Constant(config_.init_accel_bias_sigma);
  std::vector<PriorBlock> blocks = {
      {BlockKind::kPose, kPoseSize, std::vector<double>(kf.pose.begin(), kf.pose.end())},
      {BlockKind::kVector, kSpeedBiasSize,
       std::vector<double>(kf.speed_bias.begin(), kf.speed_bias.end())}};
  prior_.blocks = {kf.pose.data(), kf.speed_bias.data()};
  if (leg_bias_on()) {
    sigma.tail<kLegBiasSize>() = Vec3::Constant(config_.init_leg_bias_sigma);
    blocks.push_back({BlockKind::kVector, kLegBiasSize,
                      std::vector<double>(kf.leg_bias.begin(), kf.leg_bias.end())});
    prior_.blocks.push_back(kf.leg_bias.data());
  }
  prior_.factor = std::make_unique<LinearPriorFactor>(
      std::move(blocks), Eigen::MatrixXd(sigma.cwiseInverse().asDiagonal()),
      Eigen::VectorXd::Zero(n));
}

void SlidingWindowEstimator::AttachLegFactor(Keyframe& kf) {
  const LegVelocity* best = nullptr;
  for (const LegVelocity& v : legs_) {
    const double gap = std::abs(v.stamp - kf.stamp);
    if (gap <= config_.leg_max_gap && (best == nullptr || gap < std::abs(best->stamp - kf.stamp))) {
      best = &v;
    }
  }
  if (best == nullptr) return;
  ++counters_.leg_factors;
  // The leg velocity of B moved to the IMU point: v_WI_I = v_WB_B + omega x p_BI.
  const Vec3 bg(kf.speed_bias[3], kf.speed_bias[4], kf.speed_bias[5]);
  const Vec3 omega = GyroAt(best->stamp) - bg;
  const Vec3 v_WI_I = best->v_WB_B + omega.cross(p_BI_);
  // The IMU from the keyframe to the legs' instant, at the keyframe's predicted biases (their
  // later correction over these tens of milliseconds is neglected).
  const Vec3 ba(kf.speed_bias[6], kf.speed_bias[7], kf.speed_bias[8]);
  ImuPreintegration pre(config_.imu, bg, ba);
  const double t0 = std::min(best->stamp, kf.stamp), t1 = std::max(best->stamp, kf.stamp);
  VelocityShift shift;  // identity: compared at the keyframe's instant
  if (SaturatedBetween(t0, t1)) {
    ++counters_.legs_unshifted;
  } else {
    IntegrateImu(t0, t1, &pre);
    shift = VelocityShift::FromPreintegration(pre, best->stamp < kf.stamp);
  }
  kf.leg.reset(leg_bias_on() ? LegVelocityFactor::Create(v_WI_I, best->sigma, shift)
                             : LegVelocityFactor::CreateUnbiased(v_WI_I, best->sigma, shift));
  kf.leg_sigma = best->sigma;
}

// The legs' bias walks with the time vision sees it. Blind, nothing observes it apart from the
// IMU's velocity, whose own drift it would then follow (on synthetic data with unbiased legs,
// a bias free to walk through 5 s blind wandered 0.03 m/s and tripled the error): it is held.
void SlidingWindowEstimator::AttachLegBiasWalk(Keyframe& kf, bool vision) {
  if (!leg_bias_on() || keyframes_.size() < 2) return;
  const double dt = kf.stamp - keyframes_[keyframes_.size() - 2].stamp;
  constexpr double kHeld = 1e-6;  // [s]: an equality to within 0.005 * 1e-3 m/s
  kf.leg_walk = std::make_unique<LegBiasWalkFactor>(config_.leg_bias_walk, vision ? dt : kHeld);
}

int SlidingWindowEstimator::AddObservations(const FrameFeatures& frame, Keyframe& kf) {
  // Usable: finite, and either a known landmark or a disparity that triangulates a new one.
  std::vector<const FeatureObservation*> usable;
  usable.reserve(frame.features.size());
  for (const FeatureObservation& f : frame.features) {
    if (!f.uv_left.allFinite() || !std::isfinite(f.disparity)) {
      ++counters_.rejected_features;
      continue;
    }
    if (landmarks_.count(f.id) != 0 || f.disparity >= config_.min_disparity) usable.push_back(&f);
  }
  const int num_usable = static_cast<int>(usable.size());
  if (num_usable < config_.min_tracked) return num_usable;

  const ImuState s = StateOf(kf);
  const Mat3 R_WC = s.R_WI * geometry_.R_IC;
  const Vec3 p_WC = s.p_WI + s.R_WI * geometry_.p_IC;
  const double sigma = config_.pixel_sigma;
  for (const FeatureObservation* f : usable) {
    auto it = landmarks_.find(f->id);
    if (it == landmarks_.end()) {
      it = landmarks_.emplace(f->id, Landmark{}).first;
      const Vec3 p_WL = p_WC + R_WC * TriangulateStereo(geometry_, f->uv_left, f->disparity);
      it->second.p_W = {p_WL.x(), p_WL.y(), p_WL.z()};
    }
    Landmark& lm = it->second;
    if (!lm.observations.empty() && lm.observations.back().keyframe == kf.seq) continue;
    Observation& obs = lm.observations.emplace_back();
    obs.keyframe = kf.seq;
    if (f->disparity > 0.0) {
      const Vec3 z(f->uv_left.x(), f->uv_left.y(), f->uv_left.x() - f->disparity);
      obs.cost = std::make_unique<StereoReprojectionFactor<3>>(&geometry_, z, sigma);
    } else {
      obs.cost = std::make_unique<StereoReprojectionFactor<2>>(&geometry_, f->uv_left, sigma);
    }
  }
  return num_usable;
}

std::int64_t SlidingWindowEstimator::KeyframeIndex(std::int64_t seq) const {
  if (keyframes_.empty()) return -1;
  const std::int64_t i = seq - keyframes_.front().seq;
  return i < static_cast<std::int64_t>(keyframes_.size()) ? i : -1;
}

SlidingWindowEstimator::Keyframe* SlidingWindowEstimator::FindKeyframe(std::int64_t seq) {
  const std::int64_t i = KeyframeIndex(seq);
  return i < 0 ? nullptr : &keyframes_[static_cast<std::size_t>(i)];
}

bool SlidingWindowEstimator::LandmarkActive(const Landmark& lm) const {
  int n = 0;
  for (const Observation& o : lm.observations) n += o.outlier ? 0 : 1;
  return n >= 2;
}

bool SlidingWindowEstimator::EvaluateObservation(const Observation& obs, const Landmark& lm,
                                                 double* error_px) {
  Keyframe* kf = FindKeyframe(obs.keyframe);
  if (kf == nullptr) return false;
  const double* params[2] = {kf->pose.data(), lm.p_W.data()};
  double r[3] = {0.0, 0.0, 0.0};
  if (!obs.cost->Evaluate(params, r, nullptr)) return false;
  const int n = obs.cost->num_residuals();
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += r[k] * r[k];
  *error_px = std::sqrt(s) * config_.pixel_sigma;
  return std::isfinite(*error_px);
}

double* SlidingWindowEstimator::PoseCopy(std::size_t k) {
  return solve_params_.data() + k * (kPoseSize + kSpeedBiasSize + kLegBiasSize);
}

double* SlidingWindowEstimator::SpeedBiasCopy(std::size_t k) { return PoseCopy(k) + kPoseSize; }

double* SlidingWindowEstimator::LegBiasCopy(std::size_t k) {
  return SpeedBiasCopy(k) + kSpeedBiasSize;
}

std::vector<double*> SlidingWindowEstimator::LegFactorBlocks(double* pose, double* speed_bias,
                                                             double* leg_bias) const {
  if (leg_bias_on()) return {pose, speed_bias, leg_bias};
  return {pose, speed_bias};
}

// Ceres orders the blocks of an elimination group by their addresses, and the keyframes (deque)
// and landmarks (hash-map nodes) lie wherever the heap put them. The solve therefore works on
// copies in one contiguous array, keyframes first, then the landmarks in the map's order: the
// same blocks in the same order, so the same result, in every run.
void SlidingWindowEstimator::AddKeyframeBlocks(ceres::Problem* problem,
                                               ceres::ParameterBlockOrdering* ordering) {
  solve_params_.assign(keyframes_.size() * (kPoseSize + kSpeedBiasSize + kLegBiasSize) +
                           kPointSize * landmarks_.size(),
                       0.0);
  for (std::size_t k = 0; k < keyframes_.size(); ++k) {
    const Keyframe& kf = keyframes_[k];
    std::copy(kf.pose.begin(), kf.pose.end(), PoseCopy(k));
    std::copy(kf.speed_bias.begin(), kf.speed_bias.end(), SpeedBiasCopy(k));
    problem->AddParameterBlock(PoseCopy(k), kPoseSize, &pose_manifold_);
    problem->AddParameterBlock(SpeedBiasCopy(k), kSpeedBiasSize);
    ordering->AddElementToGroup(PoseCopy(k), 1);
    ordering->AddElementToGroup(SpeedBiasCopy(k), 1);
    if (leg_bias_on()) {
      std::copy(kf.leg_bias.begin(), kf.leg_bias.end(), LegBiasCopy(k));
      problem->AddParameterBlock(LegBiasCopy(k), kLegBiasSize);
      ordering->AddElementToGroup(LegBiasCopy(k), 1);
      if (kf.leg_walk && k > 0) {
        problem->AddResidualBlock(kf.leg_walk.get(), nullptr, LegBiasCopy(k - 1), LegBiasCopy(k));
      }
    }
    if (kf.leg) {
      problem->AddResidualBlock(kf.leg.get(), leg_huber_.get(),
                                LegFactorBlocks(PoseCopy(k), SpeedBiasCopy(k), LegBiasCopy(k)));
    }
  }
  if (prior_.factor) {
    std::vector<double*> blocks;
    for (const double* b : prior_.blocks) {
      for (std::size_t k = 0; k < keyframes_.size(); ++k) {
        if (b == keyframes_[k].pose.data()) blocks.push_back(PoseCopy(k));
        if (b == keyframes_[k].speed_bias.data()) blocks.push_back(SpeedBiasCopy(k));
        if (b == keyframes_[k].leg_bias.data()) blocks.push_back(LegBiasCopy(k));
      }
    }
    if (blocks.size() == prior_.blocks.size()) {
      problem->AddResidualBlock(prior_.factor.get(), nullptr, blocks);
    }
  }
  for (std::size_t k = 1; k < keyframes_.size(); ++k) {
    problem->AddResidualBlock(keyframes_[k].imu.get(), nullptr, PoseCopy(k - 1),
                              SpeedBiasCopy(k - 1), PoseCopy(k), SpeedBiasCopy(k));
  }
}

// The active landmarks and their observations, after the keyframes' copies; returns the
// landmarks with where their copies are.
std::vector<std::pair<SlidingWindowEstimator::Landmark*, double*>>
SlidingWindowEstimator::AddLandmarkBlocks(ceres::Problem* problem,
                                          ceres::ParameterBlockOrdering* ordering,
                                          int* num_observations) {
  std::vector<std::pair<Landmark*, double*>> points;
  double* next = PoseCopy(keyframes_.size());  // just past the last keyframe's copies
  *num_observations = 0;
  for (auto& [id, lm] : landmarks_) {
    // A point behind a camera cannot start a solve: such observations are dropped here.
    for (Observation& o : lm.observations) {
      double e = 0.0;
      if (!o.outlier && !EvaluateObservation(o, lm, &e)) o.outlier = true;
    }
    if (!LandmarkActive(lm)) continue;
    double* p_W = next;
    next += 3;
    std::copy(lm.p_W.begin(), lm.p_W.end(), p_W);
    points.emplace_back(&lm, p_W);
    ordering->AddElementToGroup(p_W, 0);
    for (Observation& o : lm.observations) {
      if (o.outlier) continue;
      const std::int64_t k = KeyframeIndex(o.keyframe);
      if (k < 0) continue;  // never: observations leave with their keyframe
      problem->AddResidualBlock(o.cost.get(), &huber_, PoseCopy(static_cast<std::size_t>(k)), p_W);
      ++*num_observations;
    }
  }
  return points;
}

bool SlidingWindowEstimator::Solve(ceres::Solver::Summary* summary) {
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  AddKeyframeBlocks(&problem, ordering.get());
  int num_observations = 0;
  const std::vector<std::pair<Landmark*, double*>> points =
      AddLandmarkBlocks(&problem, ordering.get(), &num_observations);
  const int num_landmarks = static_cast<int>(points.size());
  counters_.landmarks = num_landmarks;
  counters_.observations = num_observations;
  counters_.window_size = num_keyframes();

  ceres::Solver::Options options;
  options.linear_solver_type =
      num_landmarks > 0 ? ceres::DENSE_SCHUR : ceres::DENSE_NORMAL_CHOLESKY;
  if (num_landmarks > 0) options.linear_solver_ordering = ordering;
  options.max_num_iterations = config_.max_iterations;
  options.max_solver_time_in_seconds = config_.max_solve_time;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solve(options, &problem, summary);
  for (std::size_t k = 0; k < keyframes_.size(); ++k) {
    std::copy(PoseCopy(k), PoseCopy(k) + kPoseSize, keyframes_[k].pose.begin());
    std::copy(SpeedBiasCopy(k), SpeedBiasCopy(k) + kSpeedBiasSize,
              keyframes_[k].speed_bias.begin());
    if (leg_bias_on()) {
      std::copy(LegBiasCopy(k), LegBiasCopy(k) + kLegBiasSize, keyframes_[k].leg_bias.begin());
    }
  }
  for (const auto& [lm, p_W] : points) std::copy(p_W, p_W + 3, lm->p_W.begin());
  counters_.iterations = static_cast<int>(summary->iterations.size());
  return summary->termination_type != ceres::FAILURE;
}

int SlidingWindowEstimator::RejectOutliers() {
  int dropped = 0;
  for (auto& [id, lm] : landmarks_) {
    if (!LandmarkActive(lm)) continue;
    for (Observation& o : lm.observations) {
      double e = 0.0;
      if (o.outlier) continue;
      if (!EvaluateObservation(o, lm, &e) || e > config_.outlier_px) {
        o.outlier = true;
        ++dropped;
      }
    }
  }
  return dropped;
}

void SlidingWindowEstimator::MarginalizeOldest() {
  Keyframe& old = keyframes_.front();
  if (drop_without_prior_) {
    prior_ = {};
  } else {
    Marginalizer m;
    m.AddBlock(old.pose.data(), BlockKind::kPose, kPoseSize, true);
    m.AddBlock(old.speed_bias.data(), BlockKind::kVector, kSpeedBiasSize, true);
    if (leg_bias_on()) m.AddBlock(old.leg_bias.data(), BlockKind::kVector, kLegBiasSize, true);
    if (prior_.factor) m.AddFactor({prior_.factor.get(), nullptr, prior_.blocks});
    if (keyframes_.size() >= 2) {
      Keyframe& next = keyframes_[1];
      m.AddFactor(
          {next.imu.get(),
           nullptr,
           {old.pose.data(), old.speed_bias.data(), next.pose.data(), next.speed_bias.data()}});
      if (next.leg_walk) {
        m.AddFactor({next.leg_walk.get(), nullptr, {old.leg_bias.data(), next.leg_bias.data()}});
      }
    }
    if (old.leg) {
      m.AddFactor({old.leg.get(), leg_huber_.get(),
                   LegFactorBlocks(old.pose.data(), old.speed_bias.data(), old.leg_bias.data())});
    }
    // Landmarks first seen in the oldest keyframe go with it, with all their observations.
    for (auto& [id, lm] : landmarks_) {
      if (lm.observations.front().keyframe != old.seq || !LandmarkActive(lm)) continue;
      std::vector<FactorRef> refs;
      for (Observation& o : lm.observations) {
        if (!o.outlier)
          refs.push_back(
              {o.cost.get(), &huber_, {FindKeyframe(o.keyframe)->pose.data(), lm.p_W.data()}});
      }
      m.AddLandmark(lm.p_W.data(), refs);
    }
    prior_ = m.Marginalize();
  }
  std::erase_if(landmarks_, [&](const auto& item) {
    return item.second.observations.front().keyframe == old.seq;
  });
  keyframes_.pop_front();
  ++counters_.marginalisations;
}

bool SlidingWindowEstimator::Diverged(const ceres::Solver::Summary& summary) const {
  if (summary.termination_type == ceres::FAILURE) return true;
  for (const Keyframe& kf : keyframes_) {
    const ImuState s = StateOf(kf);
    if (!s.p_WI.allFinite() || !s.v_WI.allFinite() || !s.R_WI.allFinite()) return true;
    if (s.v_WI.norm() > config_.max_speed) return true;
    if (s.gyro_bias.norm() > config_.max_gyro_bias) return true;
    if (s.accel_bias.norm() > config_.max_accel_bias) return true;
    // A leg bias as fast as the divergence speed is no bias.
    if (Eigen::Map<const Vec3>(kf.leg_bias.data()).norm() > config_.max_speed) return true;
  }
  return false;
}

// A window gone wrong while vision still "tracks" can hold itself there: the observations that
// contradict it are dropped as outliers, the landmarks it triangulates from its wrong poses
// agree with it, and the legs' factor, far out in its Huber tail, weighs little. (Seen before
// the IMU's samples were timed as the device averages them: in a stall on the testbed's C,
// rocking +-25 deg in pitch, the window's vertical velocity ran at -0.4...-1 m/s for 8 s while
// the legs said zero.) So the legs judge the window: a difference (unrobustified, with the
// legs' bias) above leg_disagreement on every keyframe with a leg factor for
// leg_disagreement_time declares it diverged. Keyframes without one change nothing.
bool SlidingWindowEstimator::LegsDisagree() {
  const Keyframe& kf = keyframes_.back();
  if (config_.leg_disagreement <= 0.0 || kf.leg == nullptr) return false;
  // The unbiased factor reads the first two blocks only.
  const double* blocks[3] = {kf.pose.data(), kf.speed_bias.data(), kf.leg_bias.data()};
  Vec3 r = Vec3::Zero();
  if (!kf.leg->Evaluate(blocks, r.data(), nullptr)) return false;
  if (r.norm() * kf.leg_sigma <= config_.leg_disagreement) {
    disagreeing_since_ = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  if (std::isnan(disagreeing_since_)) disagreeing_since_ = kf.stamp;
  return kf.stamp - disagreeing_since_ >= config_.leg_disagreement_time;
}

Vec3 SlidingWindowEstimator::leg_bias() const {
  if (keyframes_.empty()) return Vec3::Zero();
  const auto& b = keyframes_.back().leg_bias;
  return Vec3(b[0], b[1], b[2]);
}

void SlidingWindowEstimator::UpdateLatest() {
  const Keyframe& kf = keyframes_.back();
  latest_ = ToNavState(StateOf(kf), kf.omega_I, kf.stamp);
}

void SlidingWindowEstimator::PruneBuffers() {
  const double t = keyframes_.back().stamp;
  while (imu_.size() >= 2 && imu_[1].stamp <= t) imu_.pop_front();
  while (!legs_.empty() && legs_.front().stamp < t - config_.leg_max_gap) legs_.pop_front();
}

Eigen::MatrixXd SlidingWindowEstimator::PriorHessian() const {
  if (!prior_.factor) return {};
  return prior_.factor->J().transpose() * prior_.factor->J();
}

}  // namespace weaver::vio
