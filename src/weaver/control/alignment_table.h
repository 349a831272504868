#pragma once
/// The force-ellipsoid alignment of one leg (sec 3.2, 4.2.3) tabulated over the body's
/// reference attitude, so that the control tick looks the foot orientation up instead of
/// searching for it (issues 10 and 12).
///
/// The inclination controller aligns each foot at its nominal stance position with gravity
/// taken at the body's reference roll and pitch, so the aligned orientation is a function of
/// those two angles alone. The table holds the exact search result
/// (kinematics::ForceEllipsoidAligner::Solve) at the nodes of a regular grid over the
/// attitudes the law can command, and interpolates bilinearly between them. Where the corners
/// of a cell lie in different basins of the objective (the search's answer jumps there too,
/// e.g. between the two mirror-image optima of a front leg), only the corners in the nearest
/// corner's basin are blended: a blend of two unrelated optima would be neither.

#include <vector>

#include "weaver/common/types.h"
#include "weaver/kinematics/leg_kinematics.h"

namespace weaver::control {

/// Attitudes a table covers and how finely.
struct AlignmentTableRange {
  double roll_max = 0.0;   ///< the table spans body roll in [-roll_max, roll_max] [rad]
  double pitch_max = 0.0;  ///< ... and body pitch in [-pitch_max, pitch_max] [rad]
  double step = 0.03;      ///< largest node spacing along either angle [rad] (> 0)
};

/// One leg's aligned foot orientation over the body's reference roll and pitch.
class AlignmentTable {
 public:
  /// Difference in delta or beta beyond which two nodes are taken to lie in different basins of
  /// the objective [rad]. Chosen: within one basin the optimum moves about as far as gravity
  /// turns, at most a few hundredths of a radian per cell at the shipped spacing; a basin change
  /// moves it further (0.28 rad in beta between a front leg's mirror-image optima).
  static constexpr double kBasinSpread = 0.2;

  /// An empty table (Lookup returns the default orientation).
  AlignmentTable() = default;

  /// Solves the alignment at every node (setup: one pattern search per node, ~50 us each).
  /// `aligner` is the leg's search at its stance foot; `R_BL` turns leg-frame vectors into B.
  AlignmentTable(kinematics::ForceEllipsoidAligner aligner, const Mat3& R_BL,
                 const AlignmentTableRange& range);

  /// The aligned orientation for a body at reference `roll`, `pitch` [rad], clamped to the
  /// table's range. Allocation-free, never throws; non-finite angles count as level.
  kinematics::FootOrientation Lookup(double roll, double pitch) const;

  /// Nodes along roll and pitch.
  int roll_nodes() const { return n_roll_; }
  int pitch_nodes() const { return n_pitch_; }
  /// Attitude of node (i, j) [rad].
  double roll_at(int i) const { return -roll_max_ + i * step_roll_; }
  double pitch_at(int j) const { return -pitch_max_ + j * step_pitch_; }
  /// The exact search result at node (i, j).
  const kinematics::FootOrientation& node(int i, int j) const {
    return nodes_[static_cast<std::size_t>(i * n_pitch_ + j)];
  }

 private:
  double roll_max_ = 0.0;
  double pitch_max_ = 0.0;
  double step_roll_ = 0.0;
  double step_pitch_ = 0.0;
  int n_roll_ = 0;
  int n_pitch_ = 0;
  std::vector<kinematics::FootOrientation> nodes_;  ///< row-major over (roll, pitch)
};

/// Gravity direction (unit) in B for a body at `roll` and `pitch` [rad]; non-finite angles
/// count as level.
Vec3 GravityInBody(double roll, double pitch);

}  // namespace weaver::control
