#include "weaver/experiments/recording_poses.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "weaver/experiments/recording.h"
#include "weaver/experiments/recording_blocks.h"

namespace weaver::experiments {

using namespace recording_blocks;  // NOLINT: the blocks' vocabulary

namespace {

/// Key path of the quantised body poses.
constexpr const char* kPosesQ = "frames.body_pose_q.";
/// Bytes of a frame's row of `moved` bits for `bodies` bodies.
std::size_t MovedBytes(std::size_t bodies) { return (bodies + 7) / 8; }
/// The position change of a row of `moves` that marks a jump: its position is the next row of
/// `jumps` instead.
constexpr std::int16_t kJump = std::numeric_limits<std::int16_t>::min();
/// Largest position in steps [-] a jump holds: integers that JSON and doubles hold exactly.
constexpr double kMaxJumpSteps = 9007199254740992.0;  // 2^53

}  // namespace

/// The body poses as `frames.body_pose_q` (docs/recording.md "Quantised body poses"): frame 0 in
/// steps, then per frame one bit per body that moved, and for each moved body its position
/// change in steps (or, past 32767 steps, a jump to its position in steps) and its quaternion
/// in steps. Null when a value does not fit: not finite, a frame-0 position beyond the int32
/// steps (107 km), a later one beyond 2^53 steps, or a quaternion component beyond 1; the
/// caller writes f32 poses then.
json QuantisedPosesJson(const std::vector<float>& poses, std::size_t frames, std::size_t bodies) {
  constexpr double kMaxDelta = std::numeric_limits<std::int16_t>::max();
  std::vector<std::int64_t> steps(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const bool position = i % kPoseFloats < 3;
    const double v = poses[i] / (position ? kPoseStep_m : kQuatStep);
    // A float component of a unit quaternion may exceed 1 by its rounding (1.0000001).
    if (!(std::abs(v) <= (position ? kMaxJumpSteps : kMaxDelta + 0.49))) return nullptr;
    steps[i] = std::llround(v);
  }
  const std::size_t row = bodies * kPoseFloats;
  std::vector<std::int32_t> start(row, 0);
  for (std::size_t k = 0; k < row && frames > 0; ++k) {
    if (!std::in_range<std::int32_t>(steps[k])) return nullptr;
    start[k] = static_cast<std::int32_t>(steps[k]);
  }
  std::vector<std::uint8_t> moved(frames * MovedBytes(bodies), 0);
  std::vector<std::int16_t> moves;
  json jumps = json::array();
  for (std::size_t f = 1; f < frames; ++f) {
    for (std::size_t b = 0; b < bodies; ++b) {
      const std::int64_t* now = steps.data() + (f * bodies + b) * kPoseFloats;
      const std::int64_t* before = now - row;
      // A body at rest (a stone not touched, or come to rest) costs one bit a frame.
      if (std::equal(now, now + kPoseFloats, before)) continue;
      moved[f * MovedBytes(bodies) + b / 8] |= static_cast<std::uint8_t>(1u << (b % 8));
      bool jump = false;
      for (int k = 0; k < 3; ++k) {
        jump = jump || std::abs(static_cast<double>(now[k] - before[k])) > kMaxDelta;
      }
      // Rare: a stone that fell off the course moves 1.64 m a frame after 5 s of free fall.
      if (jump) {
        jumps.push_back({now[0], now[1], now[2]});
        moves.insert(moves.end(), {kJump, 0, 0});
      } else {
        for (int k = 0; k < 3; ++k) moves.push_back(static_cast<std::int16_t>(now[k] - before[k]));
      }
      for (int k = 3; k < kPoseFloats; ++k) moves.push_back(static_cast<std::int16_t>(now[k]));
    }
  }
  return {{"p_step", kPoseStep_m},
          {"q_step", kQuatStep},
          {"start", Block(start, {bodies, std::size_t{kPoseFloats}})},
          {"moved", Block(moved, {frames, MovedBytes(bodies)})},
          {"moves", Block(moves, {moves.size() / kPoseFloats, std::size_t{kPoseFloats}})},
          {"jumps", jumps}};
}

namespace {

/// The quantisation step under `key` of `frames.body_pose_q`, checked positive and finite.
double PositiveStep(const json& q, const char* key) {
  const double v = Get<double>(q, key, kPosesQ);
  if (!(v > 0 && std::isfinite(v))) {
    throw std::runtime_error(std::string("recording: key '") + kPosesQ + key +
                             "' is not a positive number (" + q.at(key).dump() + ")");
  }
  return v;
}

/// Row `row_index` of the jumps list into p[0..2], checked: three integers within 2^53.
void ReadJump(const json& jumps, std::size_t row_index, std::int64_t* p) {
  const json* j = row_index < jumps.size() ? &jumps[row_index] : nullptr;
  const auto fits = [](const json& v) {
    return FitsInteger<std::int64_t>(v) &&
           std::abs(static_cast<double>(v.get<std::int64_t>())) <= kMaxJumpSteps;
  };
  if (!j || !j->is_array() || j->size() != 3 || !std::all_of(j->begin(), j->end(), fits)) {
    throw std::runtime_error(std::string("recording: key '") + kPosesQ + "jumps' row " +
                             std::to_string(row_index) + " is not 3 integer steps within 2^53" +
                             (j ? " (" + j->dump().substr(0, 40) + ")" : " (missing)"));
  }
  for (std::size_t k = 0; k < 3; ++k) p[k] = (*j)[k].get<std::int64_t>();
}

/// Where reading the moves and jumps back has got to.
struct MoveCursor {
  std::size_t next = 0;       ///< next row of `moves`
  std::size_t next_jump = 0;  ///< next row of `jumps`
};

/// Advances `now` (bodies x kPoseFloats steps) to frame `f` (> 0): each body whose bit is set in
/// `moved` takes the next row of `moves`, a position step or a jump, and its new quaternion.
void ApplyFrameMoves(std::size_t f, std::size_t bodies, const std::vector<std::uint8_t>& moved,
                     const std::vector<std::int16_t>& moves, const json& jumps, MoveCursor& at,
                     std::vector<std::int64_t>& now) {
  const std::size_t move_count = moves.size() / kPoseFloats;
  for (std::size_t b = 0; b < bodies; ++b) {
    if (!(moved[f * MovedBytes(bodies) + b / 8] & (1u << (b % 8)))) continue;
    if (at.next >= move_count) {
      throw std::runtime_error("recording: block 'frames.body_pose_q.moves' holds " +
                               std::to_string(move_count) +
                               " rows, fewer than the bits set in 'moved'");
    }
    const std::int16_t* m = moves.data() + at.next++ * kPoseFloats;
    if (m[0] == kJump) {
      ReadJump(jumps, at.next_jump++, &now[b * kPoseFloats]);
    } else {
      for (std::size_t k = 0; k < 3; ++k) now[b * kPoseFloats + k] += m[k];
    }
    for (std::size_t k = 3; k < kPoseFloats; ++k) now[b * kPoseFloats + k] = m[k];
  }
}

/// Checks that every row of `moves` and `jumps` was used, and `moves` holds whole rows.
void CheckAllMovesRead(std::size_t moves_size, std::size_t jumps_size, const MoveCursor& at) {
  if (at.next != moves_size / kPoseFloats || moves_size % kPoseFloats != 0) {
    throw std::runtime_error("recording: block 'frames.body_pose_q.moves' holds " +
                             std::to_string(moves_size) + " values, not 7 for each of the " +
                             std::to_string(at.next) + " bits set in 'moved'");
  }
  if (at.next_jump != jumps_size) {
    throw std::runtime_error(std::string("recording: key '") + kPosesQ + "jumps' has " +
                             std::to_string(jumps_size) + " rows, 'moves' marks " +
                             std::to_string(at.next_jump));
  }
}

}  // namespace

/// Reads `frames.body_pose_q` back into frames x bodies x kPoseFloats floats. `frames` is
/// bounded by a block already read (frames.t), so the loops are too.
std::vector<float> ReadQuantisedPoses(const json& q, std::size_t frames, std::size_t bodies) {
  const double p_step = PositiveStep(q, "p_step");
  const double q_step = PositiveStep(q, "q_step");
  const std::size_t row = bodies * kPoseFloats;
  const auto start = ReadBlock<std::int32_t>(q, "start", kPosesQ, row);
  const auto moved = ReadBlock<std::uint8_t>(q, "moved", kPosesQ, frames * MovedBytes(bodies));
  const auto moves = ReadBlock<std::int16_t>(q, "moves", kPosesQ);
  const json& jumps = Sub(q, "jumps", kPosesQ);
  if (!jumps.is_array()) {
    throw std::runtime_error(std::string("recording: key '") + kPosesQ + "jumps' is not a list");
  }
  MoveCursor at;
  std::vector<std::int64_t> now(start.begin(), start.end());
  std::vector<float> poses(frames * row);
  for (std::size_t f = 0; f < frames; ++f) {
    if (f > 0) ApplyFrameMoves(f, bodies, moved, moves, jumps, at, now);
    for (std::size_t k = 0; k < row; ++k) {
      const double s = k % kPoseFloats < 3 ? p_step : q_step;
      poses[f * row + k] = static_cast<float>(s * static_cast<double>(now[k]));
    }
  }
  CheckAllMovesRead(moves.size(), jumps.size(), at);
  return poses;
}

}  // namespace weaver::experiments
