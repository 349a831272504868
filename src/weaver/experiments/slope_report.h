#pragma once
/// The slope experiment's sections of the experiment report (issue 12 item 5): the per-set
/// table, torque and CoT against slope angle, and the sec 3.2 analysis along a stance stroke.
/// Internal to the experiments module (report.cc assembles the page).

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "weaver/experiments/ellipsoid_analysis.h"
#include "weaver/model/leg_id.h"

namespace weaver::experiments {

/// Per set, the slope experiment's table (experiment.json sets.SET.slopes), one column per set.
std::string SlopeTable(const nlohmann::json& j, const std::vector<std::string>& modes);
/// Torque and CoT against slope angle per set, one column per ramp profile.
std::string SlopeFigure(const nlohmann::json& j, const std::vector<std::string>& modes);
/// The sec 3.2 analysis along one stance stroke of `leg` (ellipsoid_analysis.h).
std::string EllipsoidFigure(const std::vector<StrokeAnalysis>& strokes,
                            const StrokeRequest& request, const std::vector<std::string>& modes,
                            LegId leg);

}  // namespace weaver::experiments
