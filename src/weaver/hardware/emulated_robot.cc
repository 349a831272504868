#include "weaver/hardware/emulated_robot.h"

#include <algorithm>

#include "weaver/model/robot_model.h"
#include "weaver/stack/measurements.h"

namespace weaver::hardware {
namespace {

dynamixel::Protocol ProtocolOf(const HardwareConfig& hw) {
  return hw.bus.protocol == 1 ? dynamixel::Protocol::kV1 : dynamixel::Protocol::kV2;
}

EmulatedServo MakeServo(const HardwareConfig& hw, const model::RobotConfig& robot, std::uint8_t id,
                        bool mx106, std::uint8_t default_firmware) {
  EmulatedServo s;
  s.id = id;
  s.model = dynamixel::FindModel(mx106 ? "MX-106" : "MX-64", ProtocolOf(hw));
  const int fw = mx106 ? hw.bus.firmware_mx106 : hw.bus.firmware_mx64;
  s.firmware = static_cast<std::uint8_t>(fw == 0 ? default_firmware : fw);
  const model::ServoConfig& c = mx106 ? robot.mx106 : robot.mx64;
  s.k_t = c.k_C();
  s.k_p = c.position_stiffness();
  return s;
}

// Whether the wiring puts an MX-106 at this ID (on any bus).
bool IsMx106(const HardwareConfig& hw, std::uint8_t id) {
  for (LegId leg : kAllLegs) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      if (hw.wiring[leg].ids[static_cast<std::size_t>(j)] == id) {
        return model::ServoTypeOf(static_cast<JointId>(j)) == model::ServoType::kMx106;
      }
    }
  }
  return false;
}

}  // namespace

std::vector<EmulatedServo> EmulatedBusServos(const HardwareConfig& hw,
                                             const model::RobotConfig& robot, int bus,
                                             std::uint8_t default_firmware) {
  std::vector<EmulatedServo> servos;
  for (LegId leg : kAllLegs) {
    if (stack::BusOf(leg) != bus) continue;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const auto id = static_cast<std::uint8_t>(hw.wiring[leg].ids[static_cast<std::size_t>(j)]);
      servos.push_back(MakeServo(
          hw, robot, id, model::ServoTypeOf(static_cast<JointId>(j)) == model::ServoType::kMx106,
          default_firmware));
    }
  }
  return servos;
}

EmulatedRobot::EmulatedRobot(const HardwareConfig& hw, const model::RobotConfig& robot,
                             bool with_imu, std::shared_ptr<ServoPlant> plant) {
  for (int b = 0; b < stack::kNumBuses; ++b) {
    ServoChainEmulator::Options o;
    o.protocol = ProtocolOf(hw);
    o.servos = EmulatedBusServos(hw, robot, b);
    o.plant = plant;
    if (plant) {
      for (EmulatedServo& s : o.servos) s.q0 = plant->InitialPosition(s.id);
    }
    std::vector<std::uint8_t> ids;
    for (const auto& s : o.servos) ids.push_back(s.id);
    ids_.push_back(ids);
    chains_.push_back(std::make_unique<ServoChainEmulator>(o));
  }
  if (with_imu) imu_ = std::make_unique<ImuEmulator>(100.0);
}

EmulatedRobot::EmulatedRobot(const HardwareConfig& hw, const model::RobotConfig& robot,
                             int num_servos, int num_buses, bool with_imu) {
  num_buses = std::max(num_buses, 1);
  const int per_bus = (num_servos + num_buses - 1) / num_buses;
  for (int b = 0; b < num_buses; ++b) {
    ServoChainEmulator::Options o;
    o.protocol = ProtocolOf(hw);
    std::vector<std::uint8_t> ids;
    for (int k = b * per_bus + 1; k <= std::min(num_servos, (b + 1) * per_bus); ++k) {
      const auto id = static_cast<std::uint8_t>(k);
      o.servos.push_back(MakeServo(hw, robot, id, IsMx106(hw, id), 41));
      ids.push_back(id);
    }
    ids_.push_back(ids);
    chains_.push_back(std::make_unique<ServoChainEmulator>(o));
  }
  if (with_imu) imu_ = std::make_unique<ImuEmulator>(100.0);
}

ServoChainEmulator* EmulatedRobot::ChainOf(std::uint8_t id) {
  for (std::size_t b = 0; b < ids_.size(); ++b) {
    if (std::find(ids_[b].begin(), ids_[b].end(), id) != ids_[b].end()) return chains_[b].get();
  }
  return nullptr;
}

}  // namespace weaver::hardware
