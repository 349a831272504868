#pragma once
/// The MuJoCo simulation behind `weaver emulate --scenario` (issue 13): the emulated servos
/// drive the simulated robot's joints and read its positions and currents back, and the
/// emulated 3DM-GX3-25 reports its IMU. `weaver robot` on the emulator's devices then walks
/// the simulated robot through the course with the real hardware backend, and nothing tells
/// it from a robot except the wire time.
///
/// The physics runs on its own thread, paced to the wall clock (one control period of the
/// world per step, never ahead of real time; behind it when the CPU cannot keep up, which the
/// result reports as the real-time factor). Until every servo's torque is on, the robot is held
/// still in its standing pose, as on a stand. Joint angles convert to servo angles with the
/// hardware config's wiring, direction and zero offset, exactly as the backend converts back.
/// The world's own bus model is bypassed (the emulator is the bus): goals act at the next
/// physics step. A servo that trips its overload in the physics reports the Overload error.

#include <memory>

#include "weaver/hardware/commands.h"

namespace weaver::apps {

/// Builds the plant of `options` (scenario, seed, config, overrides, out_dir); throws
/// ConfigError on a bad scenario or config.
std::shared_ptr<hardware::RobotPlant> MakeSimulatedPlant(const hardware::EmulateOptions& options);

}  // namespace weaver::apps
