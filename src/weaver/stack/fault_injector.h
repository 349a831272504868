#pragma once
/// Fault injection at the robot interface (issue 14): a RobotInterface that wraps another one
/// and, while a scheduled fault is active, changes what the controller reads (held, stale,
/// biased, NaN or out-of-range data, missing or frozen or noisy camera frames, servo error
/// flags) and what reaches the robot (torque off on tripped servos). The controller cannot
/// tell an injected fault from a real one. Bus faults of the real protocol are injected by
/// `weaver emulate` instead (--drop, --corrupt, --overload).
///
/// Read, ReadStereo and Write do not allocate: the frame buffers and the noise table are
/// made at construction.

#include <array>
#include <cstdint>
#include <vector>

#include "weaver/stack/faults.h"
#include "weaver/stack/robot_interface.h"

namespace weaver::stack {

/// One scheduled fault and what became of it.
struct Injection {
  FaultSpec spec;
  double started_s = kNeverSampled;  ///< robot clock when it began (kNeverSampled: never)
  double ended_s = kNeverSampled;    ///< when it ended (kNeverSampled: lasted to the end)
  bool active = false;
};

/// The wrapper (see the file comment).
class FaultInjector final : public RobotInterface {
 public:
  /// Wraps `robot` (not owned) with `faults`. Frames of `width` x `height` x `channels` can be
  /// frozen or made noisy (others pass unchanged). `seed` draws the pixel noise. Throws
  /// std::invalid_argument for a target out of its range.
  FaultInjector(RobotInterface& robot, const std::vector<FaultSpec>& faults, int width, int height,
                int channels, std::uint64_t seed);

  /// The body's position along the course [m] (the runner's ground truth), for faults that
  /// start when the body enters a segment. Call before Read.
  void SetCoursePosition(double x) { x_ = x; }

  void Start(const JointCommands& q_stand) override { robot_.Start(q_stand); }
  RobotStatus WaitForTick() override { return robot_.WaitForTick(); }
  RobotStatus Read(Measurements* m) override;
  bool ReadStereo(StereoFrame* frame) override;
  RobotStatus Write(const JointCommands& commands) override;
  void Stop() override { robot_.Stop(); }
  double control_period() const override { return robot_.control_period(); }

  /// The schedule with the times each fault began and ended.
  const std::vector<Injection>& injections() const { return injections_; }

 private:
  bool Active(FaultKind kind) const;
  void UpdateSchedule(double t);
  // Read's pieces: one active fault applied to the measurements; allocation-free, no throw.
  void Apply(const FaultSpec& f, Measurements* m);
  void SilenceBus(int bus, Measurements* m) const;
  void KillLeg(LegId leg, Measurements* m);
  void HoldServo(std::size_t i, Measurements* m) const;
  bool FitsBuffers(const StereoFrame& f) const;
  void CopyFrame(const StereoFrame& from, std::vector<std::uint8_t>* left,
                 std::vector<std::uint8_t>* right, bool noise, double sigma);

  RobotInterface& robot_;
  std::vector<Injection> injections_;
  double x_ = 0.0;
  Measurements delivered_;  ///< what the controller read last tick
  bool delivered_valid_ = false;
  std::array<bool, kNumJoints> torque_off_{};
  JointCommands out_;
  // Camera: the last delivered pair (for frozen frames) and the noisy copies.
  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  bool keeps_frames_ = false;
  std::vector<std::uint8_t> held_left_, held_right_, noisy_left_, noisy_right_;
  StereoFrame held_;
  bool held_valid_ = false;
  std::vector<float> noise_;  ///< unit-variance Gaussian samples, walked cyclically
  std::size_t noise_at_ = 0;
  std::uint64_t rng_;
};

}  // namespace weaver::stack
