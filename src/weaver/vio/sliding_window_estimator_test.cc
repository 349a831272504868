#include "weaver/vio/sliding_window_estimator.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "weaver/common/angles.h"
#include "weaver/vio/so3.h"
#include "weaver/vio/synthetic_sequence.h"

namespace weaver::vio {
namespace {

/// What one replay of a synthetic sequence through the estimator gives.
struct ReplayResult {
  std::vector<double> stamp;
  std::vector<double> position_error;  // |p_WB - true| [m]
  std::vector<double> yaw_error;       // [rad]
  std::vector<EstimatorStatus> status;
  std::vector<Vec3> leg_bias;  // the legs' bias estimate after each frame [m/s]
  Vec3 final_gyro_bias = Vec3::Zero();
  int max_keyframes = 0;
  double distance = 0.0;                   // true path length [m]
  double max_prior_min_eigen_ratio = 0.0;  // most negative lambda_min / lambda_max of priors
  EstimatorCounters counters;
};

double YawError(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::abs(WrapToPi(ToRollPitchYaw(a.toRotationMatrix()).yaw -
                           ToRollPitchYaw(b.toRotationMatrix()).yaw));
}

/// Feeds IMU and leg samples up to each frame's stamp, then the frame. The estimator starts at
/// the true pose and velocity with zero biases (the true ones are unknown to it).
/// `legs` replaces the sequence's leg velocities when given.
ReplayResult Replay(const SyntheticSequence& seq, const EstimatorConfig& config,
                    bool drop_without_prior = false,
                    const std::vector<LegVelocity>* legs = nullptr) {
  const std::vector<LegVelocity>& leg_samples = legs != nullptr ? *legs : seq.legs();
  SlidingWindowEstimator est(seq.rig(), config);
  est.set_drop_without_prior(drop_without_prior);
  NavState start = seq.TrueState(0.0);
  start.gyro_bias.setZero();
  start.accel_bias.setZero();
  est.Initialize(start);
  ReplayResult out;
  std::size_t i_imu = 0, i_leg = 0;
  Vec3 last_p = start.p_WB;
  for (const FrameFeatures& frame : seq.frames()) {
    while (i_imu < seq.imu().size() && seq.imu()[i_imu].stamp <= frame.stamp) {
      est.AddImu(seq.imu()[i_imu++]);
    }
    while (i_leg < leg_samples.size() && leg_samples[i_leg].stamp <= frame.stamp) {
      est.AddLegVelocity(leg_samples[i_leg++]);
    }
    out.status.push_back(est.AddFrame(frame));
    out.max_keyframes = std::max(out.max_keyframes, est.counters().window_size);
    const NavState truth = seq.TrueState(frame.stamp);
    out.stamp.push_back(frame.stamp);
    out.position_error.push_back((est.latest().p_WB - truth.p_WB).norm());
    out.yaw_error.push_back(YawError(est.latest().q_WB, truth.q_WB));
    out.leg_bias.push_back(est.leg_bias());
    out.distance += (truth.p_WB - last_p).norm();
    last_p = truth.p_WB;
    const Eigen::MatrixXd H = est.PriorHessian();
    if (H.size() > 0) {
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues();
      out.max_prior_min_eigen_ratio =
          std::min(out.max_prior_min_eigen_ratio, ev.minCoeff() / ev.maxCoeff());
    }
  }
  out.final_gyro_bias = est.latest().gyro_bias;
  out.counters = est.counters();
  return out;
}

void Print(const char* name, const ReplayResult& r) {
  std::printf(
      "%s: final err %.3f m over %.1f m (%.2f %%), max yaw err %.2f deg, "
      "frames %lld lost %lld outliers %lld, last solve %.2f ms\n",
      name, r.position_error.back(), r.distance, 100.0 * r.position_error.back() / r.distance,
      RadToDeg(*std::max_element(r.yaw_error.begin(), r.yaw_error.end())),
      static_cast<long long>(r.counters.frames),
      static_cast<long long>(r.counters.vision_lost_frames),
      static_cast<long long>(r.counters.outlier_observations), r.counters.solve_ms);
}

EstimatorConfig ConfigFor(const SyntheticSequence& seq) {
  EstimatorConfig config;
  config.p_BI = {seq.config().p_BI.x(), seq.config().p_BI.y(), seq.config().p_BI.z()};
  // Iterations, not wall time, bound the solve: results must not depend on machine load.
  config.max_solve_time = 1.0;
  return config;
}

// Index of the first frame of the replay stamped at or after t (its size if none).
std::size_t FirstFrameFrom(const ReplayResult& r, double t) {
  return static_cast<std::size_t>(std::lower_bound(r.stamp.begin(), r.stamp.end(), t) -
                                  r.stamp.begin());
}

double MaxOf(const std::vector<double>& v, std::size_t from, std::size_t to) {
  return *std::max_element(v.begin() + static_cast<std::ptrdiff_t>(from),
                           v.begin() + static_cast<std::ptrdiff_t>(to));
}

// About 20 m of walking (67 s at 0.3 m/s on a slow turn, with sway and bounce), 100 features a
// frame with 0.5 px noise and 2 % gross outliers, biased noisy IMU, noisy leg velocities.
TEST(SlidingWindowEstimator, DriftOverTwentyMetres) {
  const SyntheticSequence seq(SyntheticConfig{});
  const EstimatorConfig config = ConfigFor(seq);
  const ReplayResult r = Replay(seq, config);
  Print("drift", r);
  EXPECT_GT(r.distance, 19.0);
  // Bounds: 1 % of the distance (the target) and 1 deg of yaw; measured 0.13 % and
  // 0.3 deg with seed 1.
  EXPECT_LT(r.position_error.back() / r.distance, 0.01);
  EXPECT_LT(MaxOf(r.yaw_error, 0, r.yaw_error.size()), DegToRad(1.0));
  // Every frame solved with vision; outliers were found and dropped.
  EXPECT_EQ(std::count(r.status.begin(), r.status.end(), EstimatorStatus::kOk),
            static_cast<std::ptrdiff_t>(r.status.size()));
  EXPECT_GT(r.counters.outlier_observations, 0);
  // The gyro bias (unknown at start, 3.9e-3 rad/s) converges: under 15 % of it remains.
  const Vec3 bias_error = r.final_gyro_bias - seq.config().gyro_bias;
  EXPECT_LT(bias_error.norm(), 0.15 * seq.config().gyro_bias.norm());
  // The window never grows beyond N, and the priors are positive semi-definite.
  EXPECT_LE(r.max_keyframes, config.window);
  EXPECT_EQ(r.counters.marginalisations, r.counters.keyframes - (config.window - 1));
  EXPECT_GT(r.max_prior_min_eigen_ratio, -1e-9);
}

// The solve does not depend on where the heap put the states: Ceres orders an elimination
// group's blocks by address, and before the solve worked on contiguous copies, closed-loop runs
// differed from one process to the next.
TEST(SlidingWindowEstimator, SameResultWhateverTheHeapLayout) {
  SyntheticConfig sc;
  sc.duration = 12.0;
  const SyntheticSequence seq(sc);
  const EstimatorConfig config = ConfigFor(seq);
  const ReplayResult first = Replay(seq, config);
  // Holes of many sizes, so that the second replay's keyframes and landmarks land elsewhere
  // and in another order.
  std::vector<std::unique_ptr<char[]>> blocks;
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> size(16, 3000);
  for (int i = 0; i < 4000; ++i) blocks.push_back(std::make_unique<char[]>(size(rng)));
  for (std::size_t i = 0; i < blocks.size(); i += 2) blocks[i].reset();
  std::shuffle(blocks.begin(), blocks.end(), rng);
  for (std::size_t i = 0; i < blocks.size() / 2; ++i) blocks[i].reset();
  const ReplayResult second = Replay(seq, config);
  ASSERT_EQ(first.position_error.size(), second.position_error.size());
  for (std::size_t i = 0; i < first.position_error.size(); ++i) {
    ASSERT_EQ(first.position_error[i], second.position_error[i]) << "frame " << i;
    ASSERT_EQ(first.yaw_error[i], second.yaw_error[i]) << "frame " << i;
  }
}

// Marginalisation keeps the information of the past; dropping the oldest keyframe without a
// prior leaves the window's gauge and biases to the short window alone.
TEST(SlidingWindowEstimator, MarginalisationBeatsDroppingTheOldestFrame) {
  SyntheticConfig sc;
  sc.duration = 25.0;
  const SyntheticSequence seq(sc);
  const EstimatorConfig config = ConfigFor(seq);
  const ReplayResult marg = Replay(seq, config, false);
  const ReplayResult drop = Replay(seq, config, true);
  Print("marginalised", marg);
  Print("dropped", drop);
  EXPECT_LT(marg.position_error.back(), drop.position_error.back());
  EXPECT_LT(MaxOf(marg.yaw_error, 0, marg.yaw_error.size()),
            MaxOf(drop.yaw_error, 0, drop.yaw_error.size()));
}

// No features for 5 s: IMU and leg velocities carry the estimate, the status says so, and
// vision takes over again afterwards.
TEST(SlidingWindowEstimator, SurvivesFiveSecondsBlind) {
  SyntheticConfig sc;
  sc.duration = 25.0;
  sc.blind_start = 10.0;
  sc.blind_end = 15.0;
  const SyntheticSequence seq(sc);
  const ReplayResult r = Replay(seq, ConfigFor(seq));
  Print("blind", r);
  const std::size_t first_blind = FirstFrameFrom(r, sc.blind_start);
  const std::size_t first_after = FirstFrameFrom(r, sc.blind_end);
  for (std::size_t k = first_blind; k < first_after; ++k) {
    EXPECT_EQ(r.status[k], EstimatorStatus::kVisionLost) << "t = " << r.stamp[k];
  }
  EXPECT_EQ(r.counters.vision_lost_frames, static_cast<std::int64_t>(first_after - first_blind));
  // Error growth over the 1.5 m walked blind: leg velocity noise 0.02 m/s at 10 keyframes/s
  // integrates to ~1 cm; allow 10 cm (7 % of the blind distance).
  const double before = r.position_error[first_blind - 1];
  const double worst_blind = MaxOf(r.position_error, first_blind, first_after);
  std::printf("blind: error before %.3f m, worst while blind %.3f m\n", before, worst_blind);
  EXPECT_LT(worst_blind - before, 0.10);
  EXPECT_LT(MaxOf(r.yaw_error, first_blind, first_after), DegToRad(1.0));
  for (std::size_t k = first_after + 1; k < r.status.size(); ++k) {
    EXPECT_EQ(r.status[k], EstimatorStatus::kOk) << "t = " << r.stamp[k];
  }
  EXPECT_LT(r.position_error.back(), worst_blind + 0.05);
}

// Blind for 5 s while every third leg velocity is 0.15 m/s off along the walk (a slipping
// foot that the stance and load checks did not catch): the Huber loss on the leg factor keeps
// the estimate closer to the truth than the squared loss does.
TEST(SlidingWindowEstimator, TheHuberLossOnTheLegsLimitsASlipWhileBlind) {
  SyntheticConfig sc;
  sc.duration = 20.0;
  sc.blind_start = 10.0;
  sc.blind_end = 15.0;
  sc.leg_sigma = 0.018;  // vio.leg_velocity_sigma
  const SyntheticSequence seq(sc);
  std::vector<LegVelocity> slipping = seq.legs();
  int n = 0;
  for (LegVelocity& v : slipping) {
    if (v.stamp >= sc.blind_start && v.stamp < sc.blind_end && n++ % 3 == 0) {
      v.v_WB_B.x() += 0.15;
    }
  }
  EstimatorConfig robust = ConfigFor(seq);
  robust.leg_bias_walk = 0.0;  // the loss alone (the bias state has its own test)
  ASSERT_GT(robust.leg_huber, 0.0);
  EstimatorConfig squared = robust;
  squared.leg_huber = 0.0;
  const ReplayResult with = Replay(seq, robust, false, &slipping);
  const ReplayResult without = Replay(seq, squared, false, &slipping);
  const std::size_t first_after = FirstFrameFrom(with, sc.blind_end);
  const double err_with = with.position_error[first_after - 1];
  const double err_without = without.position_error[first_after - 1];
  std::printf("slip while blind: error at the end of it %.3f m with Huber, %.3f m without\n",
              err_with, err_without);
  EXPECT_GT(n, 20);
  EXPECT_LT(err_with, 0.7 * err_without);
}

// Feet that slip backwards make the legs over-read by 0.03 m/s along the walk, all the time.
// Vision sees it for 10 s, then the camera is blind for 15 s: the bias learned while seeing
// carries the estimate through; without the bias state the legs' over-read piles up. With
// unbiased legs the state costs a little: what the window learns as bias is partly vision's
// own velocity error.
TEST(SlidingWindowEstimator, TheLegBiasLearnedWhileSeeingCarriesThroughABlindSpell) {
  SyntheticConfig sc;
  sc.duration = 30.0;
  sc.blind_start = 10.0;
  sc.blind_end = 25.0;
  sc.leg_noise = 0.018;
  sc.leg_sigma = 0.018;  // vio.leg_velocity_sigma
  const SyntheticSequence seq(sc);
  std::vector<LegVelocity> slipping = seq.legs();
  for (LegVelocity& v : slipping) v.v_WB_B.x() += 0.03;
  EstimatorConfig biased = ConfigFor(seq);
  biased.leg_bias_walk = 0.002;  // the walk the state was designed with (vio_config.h)
  EstimatorConfig unbiased = biased;
  unbiased.leg_bias_walk = 0.0;
  const ReplayResult with = Replay(seq, biased, false, &slipping);
  const ReplayResult without = Replay(seq, unbiased, false, &slipping);
  const std::size_t blind_from = FirstFrameFrom(with, sc.blind_start);
  const std::size_t first_after = FirstFrameFrom(with, sc.blind_end);
  const double err_with = with.position_error[first_after - 1];
  const double err_without = without.position_error[first_after - 1];
  const Vec3 learned = with.leg_bias[blind_from - 1];
  const Vec3 held = with.leg_bias[first_after - 1];
  std::printf(
      "bias 0.03 m/s: learned (%.4f, %.4f, %.4f) m/s when the camera went blind, "
      "%.4f at the end of it; error after 15 s blind %.3f m with the bias state, "
      "%.3f m without\n",
      learned.x(), learned.y(), learned.z(), held.x(), err_with, err_without);
  EXPECT_NEAR(learned.x(), 0.03, 0.01);
  EXPECT_LT(std::abs(learned.y()), 0.01);
  EXPECT_NEAR(held.x(), learned.x(), 0.005);  // held while blind
  EXPECT_LT(err_with, 0.5 * err_without);
  EXPECT_GT(err_without, 0.3);  // 15 s at 0.03 m/s, less what the IMU holds
  for (const Vec3& b : without.leg_bias) EXPECT_EQ(b.norm(), 0.0);

  const ReplayResult honest_with = Replay(seq, biased);
  const ReplayResult honest_without = Replay(seq, unbiased);
  const double cost_with = honest_with.position_error[first_after - 1];
  const double cost_without = honest_without.position_error[first_after - 1];
  std::printf("unbiased legs: error after 15 s blind %.3f m with the bias state, %.3f without\n",
              cost_with, cost_without);
  EXPECT_LT(cost_with, 2.0 * cost_without + 0.02);
  EXPECT_LT(honest_with.leg_bias[first_after - 1].norm(), 0.015);
}

// Legs off by 0.3 m/s along the walk while vision tracks: the window follows vision, and a
// disagreement held for vio.estimator.leg_disagreement_time declares it diverged, once; one
// shorter than that (a slip within a stance) changes nothing, nor do honest legs.
TEST(SlidingWindowEstimator, DisagreeingWithTheLegsForLongerThanAStrideIsADivergence) {
  SyntheticConfig sc;
  sc.duration = 12.0;
  sc.leg_noise = 0.018;
  sc.leg_sigma = 0.018;
  const SyntheticSequence seq(sc);
  const EstimatorConfig config = ConfigFor(seq);
  ASSERT_GT(config.leg_disagreement, 0.0);
  constexpr double kFrom = 5.0;
  const auto diverged_at = [&](double spell) {
    std::vector<LegVelocity> legs = seq.legs();
    for (LegVelocity& v : legs) {
      if (v.stamp >= kFrom && v.stamp < kFrom + spell) v.v_WB_B.x() += 0.3;
    }
    const ReplayResult r = Replay(seq, config, false, &legs);
    for (std::size_t k = 0; k < r.status.size(); ++k) {
      if (r.status[k] == EstimatorStatus::kDiverged) {
        EXPECT_EQ(r.counters.leg_disagreements, 1);
        EXPECT_EQ(r.counters.diverged, 1);
        return r.stamp[k];
      }
    }
    EXPECT_EQ(r.counters.leg_disagreements, 0);
    return -1.0;
  };
  const double at = diverged_at(4.0);
  std::printf("legs 0.3 m/s off from t = %.1f s: diverged at %.2f s\n", kFrom, at);
  EXPECT_GE(at, kFrom + config.leg_disagreement_time);
  EXPECT_LT(at, kFrom + config.leg_disagreement_time + 0.5);
  EXPECT_LT(diverged_at(0.5 * config.leg_disagreement_time), 0.0);
  EXPECT_LT(diverged_at(0.0), 0.0);
}

// A foot impact that saturates the accelerometer between the legs' instant and a keyframe:
// that leg factor is compared at the keyframe's instant, not carried across the sample.
TEST(SlidingWindowEstimator, NoVelocityShiftAcrossASaturatedImuSample) {
  SyntheticConfig sc;
  sc.duration = 2.0;
  const SyntheticSequence seq(sc);
  const EstimatorConfig config = ConfigFor(seq);
  const double frame_stamp = seq.frames()[5].stamp;
  std::vector<ImuMeasurement> imu = seq.imu();
  for (ImuMeasurement& m : imu) {
    if (m.stamp > frame_stamp - 0.03 && m.stamp < frame_stamp - 0.02)
      m.f_I.z() = config.accel_range;
  }
  for (const bool saturate : {false, true}) {
    SlidingWindowEstimator est(seq.rig(), config);
    est.Initialize(seq.TrueState(0.0));
    std::size_t i_imu = 0;
    for (const FrameFeatures& frame : seq.frames()) {
      if (frame.stamp > frame_stamp + 1e-9) break;
      const auto& samples = saturate ? imu : seq.imu();
      while (i_imu < samples.size() && samples[i_imu].stamp <= frame.stamp)
        est.AddImu(samples[i_imu++]);
      LegVelocity legs;  // the legs' average 50 ms before the frame, as the controller feeds it
      legs.stamp = frame.stamp - 0.05;
      legs.v_WB_B = seq.TrueState(legs.stamp).q_WB.conjugate() * seq.TrueState(legs.stamp).v_WB;
      legs.sigma = 0.018;
      est.AddLegVelocity(legs);
      EXPECT_NE(est.AddFrame(frame), EstimatorStatus::kRejected);
    }
    EXPECT_EQ(est.counters().leg_factors, 6);
    EXPECT_EQ(est.counters().legs_unshifted, saturate ? 1 : 0);
  }
}

// Two samples at the accelerometer's full scale (a foot impact whose 10 ms averages lay beyond
// it: the readings are wrong by tens of m/s^2) while vision is weak (few features, no legs):
// with the clipped samples' error in the covariance (clip_sigma) the window follows vision
// across them; taken for the truth they carry it off by the lost impulse.
TEST(SlidingWindowEstimator, ASaturatedImpactDoesNotCarryTheWindowOff) {
  SyntheticConfig sc;
  sc.duration = 4.0;
  sc.max_features = 20;
  sc.outlier_fraction = 0.0;
  const SyntheticSequence seq(sc);
  std::vector<ImuMeasurement> clipped = seq.imu();
  for (ImuMeasurement& m : clipped) {
    if (m.stamp > 1.505 && m.stamp < 1.525) m.f_I.z() = EstimatorConfig{}.accel_range;
  }
  // The largest position error after the impact [m].
  const auto worst_after = [&](const std::vector<ImuMeasurement>& imu, double clip_sigma) {
    EstimatorConfig config = ConfigFor(seq);
    config.clip_sigma = clip_sigma;
    SlidingWindowEstimator est(seq.rig(), config);
    est.Initialize(seq.TrueState(0.0));
    std::size_t i_imu = 0;
    double worst = 0.0;
    for (const FrameFeatures& frame : seq.frames()) {
      while (i_imu < imu.size() && imu[i_imu].stamp <= frame.stamp) est.AddImu(imu[i_imu++]);
      EXPECT_NE(est.AddFrame(frame), EstimatorStatus::kRejected);
      const double error = (est.latest().p_WB - seq.TrueState(frame.stamp).p_WB).norm();
      if (frame.stamp > 1.5) worst = std::max(worst, error);
    }
    return worst;
  };
  const double no_impact = worst_after(seq.imu(), 1.0);
  const double as_read = worst_after(clipped, 0.0);
  const double with_clip_sigma = worst_after(clipped, 1.0);
  std::printf(
      "after the impact: max error %.4f m without it, %.4f m taken as read, %.4f m with "
      "clip_sigma\n",
      no_impact, as_read, with_clip_sigma);
  EXPECT_GT(as_read, 10.0 * no_impact);
  EXPECT_LT(with_clip_sigma, no_impact + 0.01);
}

TEST(SlidingWindowEstimator, BadInputGivesAStatusNotAThrow) {
  SyntheticConfig sc;
  sc.duration = 2.0;
  const SyntheticSequence seq(sc);
  SlidingWindowEstimator est(seq.rig(), ConfigFor(seq));
  EXPECT_EQ(est.AddFrame(seq.frames()[0]), EstimatorStatus::kNotInitialized);
  est.Initialize(seq.TrueState(0.0));
  // No IMU data yet: rejected.
  EXPECT_EQ(est.AddFrame(seq.frames()[0]), EstimatorStatus::kRejected);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ImuMeasurement bad_imu;
  bad_imu.f_I.x() = nan;
  est.AddImu(bad_imu);
  LegVelocity bad_leg;
  bad_leg.sigma = 0.0;
  est.AddLegVelocity(bad_leg);
  EXPECT_EQ(est.counters().rejected_imu, 1);
  EXPECT_EQ(est.counters().rejected_legs, 1);
  for (const ImuMeasurement& m : seq.imu()) est.AddImu(m);
  FrameFeatures frame = seq.frames()[0];
  frame.features[0].uv_left.x() = nan;
  EXPECT_EQ(est.AddFrame(frame), EstimatorStatus::kOk);
  EXPECT_EQ(est.counters().rejected_features, 1);
  FrameFeatures nan_stamp = seq.frames()[1];
  nan_stamp.stamp = nan;
  EXPECT_EQ(est.AddFrame(nan_stamp), EstimatorStatus::kRejected);
  // Same stamp again: rejected; empty frame: vision lost.
  EXPECT_EQ(est.AddFrame(seq.frames()[0]), EstimatorStatus::kRejected);
  FrameFeatures empty;
  empty.stamp = seq.frames()[1].stamp;
  EXPECT_EQ(est.AddFrame(empty), EstimatorStatus::kVisionLost);
  EXPECT_EQ(est.counters().rejected_frames, 3);
}

TEST(SlidingWindowEstimator, PropagateFollowsTheImuBetweenFrames) {
  SyntheticConfig sc;
  sc.duration = 3.0;
  const SyntheticSequence seq(sc);
  SlidingWindowEstimator est(seq.rig(), ConfigFor(seq));
  NavState start = seq.TrueState(0.0);
  est.Initialize(start);
  for (const ImuMeasurement& m : seq.imu()) est.AddImu(m);
  for (const LegVelocity& v : seq.legs()) est.AddLegVelocity(v);
  for (const FrameFeatures& f : seq.frames()) ASSERT_EQ(est.AddFrame(f), EstimatorStatus::kOk);
  const double t = est.latest().stamp + 0.05;
  const NavState p = est.Propagate(t);
  const NavState truth = seq.TrueState(t);
  EXPECT_DOUBLE_EQ(p.stamp, t);
  // 50 ms of IMU on top of a ~mm keyframe error.
  EXPECT_LT((p.p_WB - truth.p_WB).norm(), 0.01);
  EXPECT_LT((p.v_WB - truth.v_WB).norm(), 0.02);
}

}  // namespace
}  // namespace weaver::vio
