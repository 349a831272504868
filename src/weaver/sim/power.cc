#include "weaver/sim/power.h"

#include <limits>

#include "weaver/common/types.h"

namespace weaver::sim {

PowerBreakdown ComputeBatteryPower(const PowerConfig& config, double servo_bus_power) {
  PowerBreakdown p;
  p.computers = static_cast<double>(config.computers) * config.computer_power;
  p.servos = servo_bus_power;
  p.total = p.computers + servo_bus_power / config.regulator_efficiency;
  p.voltage = config.battery_voltage;
  p.current = p.total / p.voltage;
  return p;
}

double InstantaneousCot(double voltage, double current, double mass, double speed) {
  if (speed <= 0.0) return std::numeric_limits<double>::infinity();
  return voltage * current / (mass * kGravity * speed);
}

double AveragedCot(std::span<const double> power_samples, double mass, double dx, double dt) {
  if (power_samples.empty() || dt <= 0.0 || dx <= 0.0) {
    return std::numeric_limits<double>::infinity();
  }
  double sum = 0.0;
  for (double p : power_samples) sum += p;
  const double mean_power = sum / static_cast<double>(power_samples.size());
  return mean_power / (mass * kGravity * dx / dt);
}

}  // namespace weaver::sim
