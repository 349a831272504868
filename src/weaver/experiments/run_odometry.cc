#include "weaver/experiments/run_odometry.h"

#include "weaver/common/angles.h"
#include "weaver/experiments/recorder.h"
#include "weaver/experiments/trajectory_error.h"
#include "weaver/sim/world.h"
#include "weaver/stack/controller.h"
#include "weaver/vio/vio_types.h"

namespace weaver::experiments {
namespace {

// Labels of what the run approximates (summary.json "approximations").
void AddOdometryLabel(estimation::OdometrySource source, RunSummary* summary) {
  switch (source) {
    case estimation::OdometrySource::kVio:
      return;  // the paper's kind of estimate: nothing approximated
    case estimation::OdometrySource::kLegInertial:
      summary->approximations.push_back(
          "odometry: leg-inertial (IMU attitude + stance-leg kinematics, stance from the gait "
          "schedule) instead of the paper's visual-inertial odometry");
      return;
    case estimation::OdometrySource::kGroundTruth:
      summary->approximations.push_back(
          "odometry: ground truth (ablation): the path follower and the terrain map use the "
          "simulator's body pose instead of the visual-inertial odometry");
      return;
  }
}

}  // namespace

// The summary's odometry source: the navigation pose's, or the VIO's beside the truth.
std::string EvaluatedSourceName(const stack::ControllerConfig& c) {
  return c.vio_beside_truth ? "vio-beside-ground-truth" : OdometrySourceName(c.odometry);
}

void AddOdometryLabels(const stack::ControllerConfig& c, RunSummary* summary) {
  AddOdometryLabel(c.odometry, summary);
  if (c.vio_beside_truth) {
    summary->approximations.push_back(
        "odometry: the visual-inertial odometry runs beside ground-truth navigation "
        "(controller.vio_beside_truth): its error is reported, nothing navigates on it");
  }
}

// The evaluated pose (the navigation pose, or the VIO's beside ground-truth navigation) against
// the ground truth over the logged rows (trajectory_error.h), with the last tick's pair added
// when the log left it out. On ground-truth navigation alone the pose is the truth: nothing is
// evaluated, the figures stay 0 and the summary says so.
OdometrySummary EvaluateOdometry(const sim::World& world, const stack::Controller& controller,
                                 const Recorder& recorder) {
  OdometrySummary o;
  const stack::ControllerConfig& cc = controller.config().controller;
  o.source = EvaluatedSourceName(cc);
  TrajectoryPair pair = TrajectoriesFromSeries(recorder.series());
  const estimation::PoseEstimate& pose = controller.evaluated_pose();
  if (pose.valid && (pair.truth.empty() || world.time() > pair.truth.back().t)) {
    pair.truth.push_back(
        {world.time(), world.X_WB().translation(), ToRollPitchYaw(world.X_WB().linear()).yaw});
    pair.estimate.push_back({world.time(), pose.p_WB, pose.yaw});
  }
  if (cc.odometry == estimation::OdometrySource::kGroundTruth && !cc.vio_beside_truth) {
    o.note = "navigation on ground truth: no odometry error to report";
    o.errors.distance_m = pair.truth.empty() ? 0.0 : DistanceTravelled(pair.truth).back();
    return o;
  }
  o.evaluated = true;
  o.errors = EvaluateTrajectory(pair.estimate, pair.truth);
  if (const vio::VioCounters* c = controller.vio_counters(); c != nullptr && c->frames > 0) {
    VioFrontEndSummary& f = o.front_end;
    const double n = static_cast<double>(c->frames);
    f.present = true;
    f.frames = c->frames;
    f.blind_frames = c->blind_frames;
    f.leg_factor_share = static_cast<double>(c->leg_factor_frames) / n;
    f.features = static_cast<double>(c->features) / n;
    f.tracked = static_cast<double>(c->features_tracked) / n;
    f.detected = static_cast<double>(c->features_detected) / n;
    f.lost = static_cast<double>(c->features_lost) / n;
    f.rejected = static_cast<double>(c->features_rejected) / n;
    f.stereo_matched =
        c->features > 0 ? static_cast<double>(c->stereo_matched) / static_cast<double>(c->features)
                        : 0.0;
    f.stereo_ambiguous = static_cast<double>(c->stereo_ambiguous) / n;
    f.stereo_no_round_trip = static_cast<double>(c->stereo_no_round_trip) / n;
    f.stereo_refine_failed = static_cast<double>(c->stereo_refine_failed) / n;
    f.leg_bias_estimate_forward = c->leg_bias_forward_sum / n;
    f.leg_bias_estimate_lateral = c->leg_bias_lateral_sum / n;
  }
  return o;
}

// The legs' velocity factor against the truth, beside the front end's figures (vio only).
void AddLegVelocityCheck(const LegVelocityFigures& legs, VioFrontEndSummary* f) {
  if (!f->present) return;
  f->leg_velocity_checked = legs.checked;
  f->leg_velocity_bias_forward = legs.bias.x();
  f->leg_velocity_bias_lateral = legs.bias.y();
  f->leg_velocity_bias_vertical = legs.bias.z();
  f->leg_velocity_rms_forward = legs.rms.x();
  f->leg_velocity_rms_lateral = legs.rms.y();
  f->leg_velocity_rms_vertical = legs.rms.z();
  f->leg_velocity_forward_ratio = legs.forward_ratio();
}

}  // namespace weaver::experiments
