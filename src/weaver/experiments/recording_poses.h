#pragma once
/// The body poses of a recording quantised (docs/recording.md "Quantised body poses"):
/// `frames.body_pose_q` of recording.json, written and read back.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

namespace weaver::experiments {

/// The poses (frames x bodies x [x, y, z, qw, qx, qy, qz], f32) as `frames.body_pose_q`; null
/// when a value does not fit the quantisation (the caller writes f32 poses then).
nlohmann::json QuantisedPosesJson(const std::vector<float>& poses, std::size_t frames,
                                  std::size_t bodies);

/// The poses back from `frames.body_pose_q`; std::runtime_error naming the key path of what
/// is missing, malformed or inconsistent.
std::vector<float> ReadQuantisedPoses(const nlohmann::json& q, std::size_t frames,
                                      std::size_t bodies);

}  // namespace weaver::experiments
