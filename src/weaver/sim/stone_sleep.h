#pragma once
/// Sleeping loose stones: a stone that has come to rest, with nothing moving near it, leaves the
/// collision detection and the solver until something comes near again.
///
/// MuJoCo 2.2.2 has no deactivation of bodies at rest (the "sleeping" or "deactivation" of
/// Bullet, PhysX and ODE's auto-disable), so a stone lying still on the 1 cm relief keeps
/// several heightfield contacts, each a cone of three constraint rows and a libccd MPR query
/// against every prism under it, on every step. On the testbed its 17 stones cost about 2.4
/// times the robot's own physics while the robot stands 3.5 m from them (docs/rendering.md).
///
/// The rule, checked once per control period, before its physics steps (World::Step):
///   - near: a stone is near a geom when their centres are closer than the sum of their
///     bounding radii (mjModel geom_rbound) plus `wake_margin`;
///   - at rest: a stone's linear speed is below `speed` and its angular speed below
///     `angular_speed`; its rest time counts the control periods it has stayed so;
///   - falls asleep: stones near each other form a group; an awake group all of whose stones
///     have rested `time` and none of which is near a robot geom falls asleep together;
///   - wakes: a sleeping stone near a robot geom or near an awake stone wakes (repeated until no
///     more wake, so a moving stone wakes the pile it runs into).
/// A sleeping stone has its contact bits cleared (no collision pairs at all), its velocity
/// zeroed and its weight carried by an applied force at its centre of mass, so that it keeps
/// its pose exactly; waking restores the contact bits and removes the force. Its resting
/// contacts come back on the next step from the same pose.
///
/// What it changes in the physics: a resting stone no longer creeps (MuJoCo's soft contacts let
/// it, a real stone would not), and contacts nothing touches are not computed. The wake margin
/// must cover what a robot geom or a stone can travel in one control period (0.05 m at
/// 100 Hz: 5 m/s).

#include <cstdint>
#include <vector>

#include "weaver/sim/mujoco_fwd.h"
#include "weaver/sim/sim_config.h"

namespace weaver::sim {

/// Counters of the sleeping stones since construction.
struct StoneSleepCounters {
  int stones = 0;               ///< loose stones in the model
  int asleep = 0;               ///< asleep now
  std::uint64_t sleeps = 0;     ///< times a stone fell asleep
  std::uint64_t wakes = 0;      ///< times a stone woke
  double asleep_stone_s = 0.0;  ///< stone-seconds spent asleep [s]
  double awake_stone_s = 0.0;   ///< stone-seconds spent awake [s]
};

/// The stones of one world (see the file comment). Setup allocates; the per-step and per-period
/// calls do not.
class StoneSleep {
 public:
  /// Finds the loose stones (bodies with a free joint and one geom, other than `robot_root`'s
  /// subtree) in `m`. With `config.enabled` false every call is a no-op.
  StoneSleep(const mjModel* m, int robot_root, const StoneSleepConfig& config);

  /// Before each mj_step: holds every sleeping stone (zero velocity, weight carried).
  void HoldSleeping(mjData* d) const;
  /// Once per control period of length dt [s], before its steps: rest times, then waking and
  /// falling asleep, on the current state. Writes the contact bits of the stones that change
  /// state into `m`.
  void Update(mjModel* m, mjData* d, double dt);

  /// Whether stone k (in body order) is asleep.
  bool asleep(int k) const { return asleep_[static_cast<std::size_t>(k)] != 0; }
  /// The MuJoCo body id of stone k.
  int body(int k) const { return stone_body_[static_cast<std::size_t>(k)]; }
  /// Counters since construction.
  const StoneSleepCounters& counters() const { return counters_; }

 private:
  bool Near(const mjData* d, int k, int geom, double rbound) const;
  bool NearRobot(const mjData* d, int k) const;
  void Sleep(mjModel* m, mjData* d, int k);
  void Wake(mjModel* m, mjData* d, int k);
  int Find(int k);

  StoneSleepConfig config_;
  std::vector<int> stone_body_;  ///< body id per stone
  std::vector<int> stone_geom_;  ///< its geom
  std::vector<int> stone_dof_;   ///< its free joint's first dof
  std::vector<int> stone_qpos_;  ///< its free joint's first qpos
  std::vector<int> contype_;     ///< contact bits to restore on waking
  std::vector<int> conaffinity_;
  std::vector<double> mass_;       ///< [kg]
  std::vector<double> rest_s_;     ///< time at rest [s]
  std::vector<double> held_qpos_;  ///< 7 per stone: the pose a sleeping stone keeps
  std::vector<char> asleep_;
  std::vector<char> near_robot_;
  std::vector<int> group_;            ///< union-find parent per stone (Update)
  std::vector<char> group_ready_;     ///< per group root: may fall asleep (Update)
  std::vector<double> stone_rbound_;  ///< its bounding radius [m]
  std::vector<int> robot_geoms_;      ///< geoms of the robot's subtree
  std::vector<double> robot_rbound_;  ///< their bounding radii [m]
  StoneSleepCounters counters_;
};

}  // namespace weaver::sim
