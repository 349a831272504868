#pragma once
/// A run's odometry judged against the simulator's truth (summary.json `odometry`): which pose
/// is judged, the labels that say so, the trajectory errors over the logged rows
/// (trajectory_error.h) and the VIO front end's figures.

#include <string>

#include "weaver/experiments/leg_velocity_check.h"
#include "weaver/experiments/run_summary.h"
#include "weaver/stack/stack_config.h"

namespace weaver::sim {
class World;
}  // namespace weaver::sim

namespace weaver::stack {
class Controller;
}  // namespace weaver::stack

namespace weaver::experiments {

class Recorder;

/// The summary's odometry source: the navigation pose's, or "vio-beside-ground-truth".
std::string EvaluatedSourceName(const stack::ControllerConfig& c);

/// The approximations the odometry settings stand for (summary.json "approximations").
void AddOdometryLabels(const stack::ControllerConfig& c, RunSummary* summary);

/// The evaluated pose (the navigation pose, or the VIO's beside ground-truth navigation)
/// against the ground truth over the recorder's rows, with the last tick's pair added when the
/// log left it out, and the front end's per-frame figures (vio). On ground-truth navigation
/// alone nothing is evaluated: the figures stay 0 and the note says so.
OdometrySummary EvaluateOdometry(const sim::World& world, const stack::Controller& controller,
                                 const Recorder& recorder);

/// The legs' velocity factor against the truth, beside the front end's figures (vio only).
void AddLegVelocityCheck(const LegVelocityFigures& legs, VioFrontEndSummary* f);

}  // namespace weaver::experiments
