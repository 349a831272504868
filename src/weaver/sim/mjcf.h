#pragma once
/// MuJoCo model of the robot on a terrain, generated from the model::RobotModel (the single source
/// of geometry, masses, limits and servo constants: nothing is written by hand).
///
/// Model layout (names are part of the interface; see the helpers below):
///   body "torso" (free joint "root"): box body_size, mass body_mass + battery_mass, frame B;
///     site "imu" at the camera mount, axes along B; cameras kLeftCameraName/kRightCameraName.
///   per leg, bodies "<LEG>_<joint>" (LEG in kLegNames, joint in kJointNames) chained exactly as
///     model::LegGeometry: Rz coxa, Tx, Rx coxa_t, Tx, Ry femur, Tx, Ry tibia, Tx, Ry tarsus, Tx;
///     each body carries the hinge of the same name and its link (capsule, mass at the midpoint);
///     foot sphere geom "<LEG>_foot" (massless) centred on the foot tip F.
///   motor actuators named like the joints, in JointIndex order.
///   the terrain hfield geom "terrain" (data filled after loading, see hfield.h); in the visual
///     model the tiles "terrain_tile_<k>" instead.
/// Collision filtering: robot contype 2 / conaffinity 1, terrain 1 / 2, so the robot touches
/// the ground but never itself.

#include <string>

#include "weaver/model/leg_id.h"
#include "weaver/model/robot_model.h"
#include "weaver/sim/camera_config.h"
#include "weaver/sim/mujoco_fwd.h"
#include "weaver/sim/sim_config.h"
#include "weaver/sim/terrain.h"

namespace weaver::sim {

/// Name of the robot's root body (frame B) and its free joint.
inline constexpr const char* kTorsoBodyName = "torso";
inline constexpr const char* kRootJointName = "root";
/// Site of the IMU and names of its MuJoCo sensors.
inline constexpr const char* kImuSiteName = "imu";
inline constexpr const char* kImuGyroName = "imu_gyro";
inline constexpr const char* kImuAccelName = "imu_accel";
inline constexpr const char* kImuQuatName = "imu_quat";

/// "<LEG>_<joint>", e.g. "LF_coxa_t": name of the joint, its link body and its actuator.
std::string JointName(LegId leg, JointId joint);
/// "<LEG>_foot": the foot sphere geom.
std::string FootGeomName(LegId leg);

/// The complete MJCF of the robot standing over `terrain` at config.physics.start_xy. With
/// `with_decoration` it is the visual model of the cameras (never for physics): the grass blades
/// of grass.h are added and the terrain is drawn in tiles (hfield.h, TerrainTiles) instead of the
/// single hfield "terrain". Throws std::invalid_argument on an empty heightfield.
std::string BuildWorldMjcf(const model::RobotModel& robot, const SimConfig& config,
                           const Terrain& terrain, const CameraConfig& camera,
                           bool with_decoration);

/// Compiles MJCF text with mj_loadXML from an in-memory file (MuJoCo's VFS). Returns nullptr and
/// sets *error to MuJoCo's message if the model is rejected. Free the result with mj_deleteModel.
/// The hfield data is left zero: fill it with FillHeightfield (hfield.h).
mjModel* LoadMjcfString(const std::string& xml, std::string* error);

}  // namespace weaver::sim
