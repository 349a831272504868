#pragma once
/// Electrical power at the battery and the energetic cost of transport (sec 5.4, eq. 23).

#include <span>

#include "weaver/sim/sim_config.h"

namespace weaver::sim {

/// Power flows of one instant [W], voltage [V] and current [A] at the battery.
struct PowerBreakdown {
  double computers = 0.0;  ///< on-board PCs [W]
  double servos = 0.0;     ///< sum of servo electrical power on the servo bus [W]
  double total = 0.0;      ///< at the battery: computers + servos / regulator efficiency [W]
  double voltage = 0.0;    ///< battery voltage U [V]
  double current = 0.0;    ///< battery current I = total / U [A]
};

/// Battery power for a given sum of servo bus power [W]: the PCs draw directly from the
/// battery, the servos through the regulator (config.regulator_efficiency).
PowerBreakdown ComputeBatteryPower(const PowerConfig& config, double servo_bus_power);

/// Instantaneous cost of transport (23): U I / (m g v). mass [kg], speed v [m/s] (ground
/// truth). Returns +infinity when v <= 0 (no transport).
double InstantaneousCot(double voltage, double current, double mass, double speed);

/// Averaged cost of transport (23): ((1/n) sum U_i I_i) / (m g dx/dt) over n power samples
/// [W] taken while the robot travelled dx [m] in dt [s]. +infinity when dx/dt <= 0 or n = 0.
double AveragedCot(std::span<const double> power_samples, double mass, double dx, double dt);

}  // namespace weaver::sim
