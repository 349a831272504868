#pragma once
/// A recording of everything the odometry was given (`runner.vio_log`), and its replay: a
/// dataset of the robot's own walk, as EuRoC is one for a drone, so that an estimator or front
/// end variant can be compared with the shipped one on exactly the frames and samples that
/// troubled it. In the closed loop the robot navigates on its estimate, so a changed estimator
/// walks another path; replayed, every variant sees the same inputs.
///
/// A log is a directory:
///   log.csv      one line per event, in the order the odometry met them; numbers in their
///                shortest exact text (std::to_chars), so a replay reads back the same bits:
///                  rig,width,height,fx,fy,cx,cy,baseline,x,y,z,r00,r01,...,r22   (X_BC, first)
///                  imu_mount,x,y,z                     (vio.estimator.p_BI as the robot had it)
///                  start,<state>  /  restart,<state>   (Initialize / Restart)
///                  imu,stamp,wx,wy,wz,fx,fy,fz          (QueueImu)
///                  leg,stamp,span,vx,vy,vz,sigma,num_stance   (QueueLegVelocity)
///                  frame,index,stamp,images            (ProcessFrame; images 0: a blind frame)
///                  result,status,<state>               (what the frame gave, online)
///                  truth,t,x,y,z,qw,qx,qy,qz           (the judge's pose at the frame; optional)
///                with <state> = stamp,px,py,pz,qw,qx,qy,qz,vx,vy,vz,bgx,bgy,bgz,bax,bay,baz
///   frames/      NNNNNN_l.png, NNNNNN_r.png: the gray pair of frame NNNNNN (lossless)
///
/// Samples are written at camera rate (the rings hold them between frames), so recording adds
/// nothing to the control tick.

#include <cstdio>
#include <string>
#include <vector>

#include "weaver/common/types.h"
#include "weaver/vio/sliding_window_estimator.h"
#include "weaver/vio/vio_config.h"
#include "weaver/vio/vio_types.h"

namespace cv {
class Mat;
}  // namespace cv

namespace weaver::vio {

/// Writes a log (see the file comment). Setup allocates; every call may allocate and write.
class OdometryLogWriter {
 public:
  /// Creates `dir` (and dir/frames) and opens dir/log.csv; std::runtime_error naming the path
  /// when it cannot.
  explicit OdometryLogWriter(const std::string& dir);
  ~OdometryLogWriter();
  OdometryLogWriter(const OdometryLogWriter&) = delete;
  OdometryLogWriter& operator=(const OdometryLogWriter&) = delete;

  /// The rig and the IMU's mount (the odometry writes them when it is given the log).
  void Setup(const StereoRig& rig, const Vec3& p_BI);
  /// Initialize (restart = false) or Restart.
  void Start(const NavState& state, bool restart);
  void Imu(const ImuMeasurement& m);
  void Leg(const LegVelocity& v);
  /// A frame: the gray pair (empty Mats: a blind frame) at `stamp`.
  void Frame(const cv::Mat& left, const cv::Mat& right, double stamp);
  /// What the frame gave online.
  void Result(EstimatorStatus status, const NavState& state);
  /// The judge's pose at the last frame (simulator: the body's true pose at robot time t).
  void Truth(double t, const Vec3& p_WB, const Eigen::Quaterniond& q_WB);
  /// Frames written so far.
  int frames() const { return frames_; }

 private:
  std::string dir_;
  std::FILE* file_ = nullptr;
  int frames_ = 0;
};

/// One event of a log, as read back.
struct LogEvent {
  enum class Kind { kStart, kRestart, kImu, kLeg, kFrame, kResult, kTruth };
  Kind kind = Kind::kImu;
  NavState state;  ///< kStart, kRestart, kResult
  ImuMeasurement imu;
  LegVelocity leg;
  int frame = -1;       ///< kFrame: index (its images: frames/NNNNNN_{l,r}.png)
  double stamp = 0.0;   ///< kFrame: exposure time; kTruth: robot time [s]
  bool images = false;  ///< kFrame: false for a blind frame
  EstimatorStatus status = EstimatorStatus::kOk;             ///< kResult
  Vec3 p_WB = Vec3::Zero();                                  ///< kTruth
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< kTruth
};

/// A log read back.
struct OdometryLog {
  std::string dir;
  StereoRig rig;
  Vec3 p_BI = Vec3::Zero();
  std::vector<LogEvent> events;
};

/// Reads dir/log.csv (images are read during the replay). weaver::ConfigError naming the file,
/// the line and what is wrong for a missing or malformed log.
OdometryLog ReadOdometryLog(const std::string& dir);

/// Name of an EstimatorStatus in a log ("ok", "vision-lost", ...).
const char* EstimatorStatusName(EstimatorStatus status);

/// One frame of a replay, beside what the log recorded for it.
struct ReplayedFrame {
  int frame = -1;
  double stamp = 0.0;
  EstimatorStatus status = EstimatorStatus::kOk;  ///< the replay's
  NavState state;                                 ///< the replay's state of B after the frame
  bool has_online = false;
  EstimatorStatus online_status = EstimatorStatus::kOk;
  NavState online;  ///< the recorded online state after the frame
  bool has_truth = false;
  Vec3 p_truth = Vec3::Zero();
  Eigen::Quaterniond q_truth = Eigen::Quaterniond::Identity();
  int features = 0;                              ///< features the replay's front end handed on
  int matched = 0;                               ///< of those, with a left-right match
  int tracked = 0;                               ///< carried over from the previous frame
  int rejected = 0;                              ///< dropped as outliers
  std::vector<FeatureObservation> observations;  ///< what the front end handed on
};

/// Replays `log` through a fresh odometry with `config` (its estimator.p_BI replaced by the
/// log's, as the robot set it; each leg velocity's std is config.leg_velocity_sigma, as the
/// controller's feed sets it): the same calls in the same order, the recorded restarts
/// included. What the feed decided is fixed in the log: which leg velocities were queued
/// (vio.leg_min_support, vio.leg_velocity_period) and when the window restarted. A frame whose
/// images cannot be read: weaver::ConfigError naming the file.
std::vector<ReplayedFrame> ReplayOdometryLog(const OdometryLog& log, const VioConfig& config);

}  // namespace weaver::vio
