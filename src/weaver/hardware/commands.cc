#include "weaver/hardware/commands.h"

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <utility>

#include "weaver/dynamixel/bus.h"
#include "weaver/dynamixel/control_table.h"
#include "weaver/hardware/emulated_robot.h"
#include "weaver/stack/measurements.h"

namespace weaver::hardware {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

int BadInput(const std::string& message) {
  std::fprintf(stderr, "weaver servo: %s\n", message.c_str());
  return kExitBadInput;
}

std::atomic<bool> g_signalled{false};
extern "C" void OnSignal(int) { g_signalled = true; }

// Pings `id`; on success prints nothing and fills the model.
const dynamixel::ModelInfo* ModelOf(dynamixel::Bus& bus, int id, dynamixel::PingInfo* info) {
  const dynamixel::Reply r = bus.Ping(static_cast<std::uint8_t>(id), info);
  if (r.result != dynamixel::BusResult::kOk) {
    std::fprintf(stderr, "weaver servo: ID %d: %s\n", id,
                 std::string(dynamixel::BusResultName(r.result)).c_str());
    return nullptr;
  }
  const dynamixel::ModelInfo* m = dynamixel::FindModel(info->model_number);
  if (m == nullptr) {
    std::fprintf(stderr, "weaver servo: ID %d: model number %d has no register map here\n", id,
                 info->model_number);
  }
  return m;
}

std::string KnownRegisters(const dynamixel::ModelInfo& m) {
  std::string s;
  for (const auto& r : m.registers) s += (s.empty() ? "" : ", ") + std::string(r.name);
  return s;
}

}  // namespace

int ServoCommand(const ServoOptions& o) {
  const std::vector<std::string> actions = {"scan", "ping", "read", "write", "set-id", "reboot"};
  if (std::find(actions.begin(), actions.end(), o.action) == actions.end()) {
    return BadInput("action '" + o.action + "' is not one of scan, ping, read, write, set-id, " +
                    "reboot");
  }
  if (o.protocol != 1 && o.protocol != 2) {
    return BadInput("--protocol: value '" + std::to_string(o.protocol) + "' is not 1 or 2");
  }
  if (o.action != "scan" && (o.id < 0 || o.id > dynamixel::kMaxServoId)) {
    return BadInput("--id: value '" + std::to_string(o.id) + "' is not a servo ID 0..252 (" +
                    o.action + " needs --id)");
  }
  const auto protocol = o.protocol == 1 ? dynamixel::Protocol::kV1 : dynamixel::Protocol::kV2;
  std::unique_ptr<dynamixel::FdStream> port;
  try {
    port = dynamixel::OpenSerialPort(o.port, o.baud);
  } catch (const std::runtime_error& e) {
    return BadInput(std::string("--port: ") + e.what());
  }
  dynamixel::BusOptions options;
  options.reply_latency_s = o.timeout_ms * 1e-3;
  options.retries = o.action == "scan" ? 0 : 2;
  dynamixel::Bus bus(port.get(), protocol, options);

  if (o.action == "scan") {
    nlohmann::json list = nlohmann::json::array();
    if (!o.json) std::printf("%4s  %12s  %-8s  %8s\n", "id", "model_number", "model", "firmware");
    for (int id = 0; id <= std::min(o.max_id, static_cast<int>(dynamixel::kMaxServoId)); ++id) {
      dynamixel::PingInfo info;
      if (bus.Ping(static_cast<std::uint8_t>(id), &info).result != dynamixel::BusResult::kOk) {
        continue;
      }
      const dynamixel::ModelInfo* m = dynamixel::FindModel(info.model_number);
      const std::string name = m ? m->name : "unknown";
      list.push_back({{"id", id},
                      {"model_number", info.model_number},
                      {"model", name},
                      {"firmware", info.firmware}});
      if (!o.json) {
        std::printf("%4d  %12d  %-8s  %8d\n", id, info.model_number, name.c_str(), info.firmware);
      }
    }
    if (o.json) std::printf("%s\n", list.dump().c_str());
    std::fprintf(stderr, "weaver servo: scan found %zu servo(s) on %s (protocol %d, %d bit/s)\n",
                 list.size(), o.port.c_str(), o.protocol, o.baud);
    return kExitOk;
  }

  dynamixel::PingInfo info;
  const dynamixel::ModelInfo* model = ModelOf(bus, o.id, &info);
  if (o.action == "ping") {
    if (model == nullptr && info.model_number == 0) return kExitFailure;
    if (o.json) {
      std::printf("%s\n", nlohmann::json{{"id", o.id},
                                         {"model_number", info.model_number},
                                         {"model", model ? model->name : "unknown"},
                                         {"firmware", info.firmware}}
                              .dump()
                              .c_str());
    } else {
      std::printf("ID %d: %s (model number %d), firmware %d\n", o.id,
                  model ? model->name : "unknown", info.model_number, info.firmware);
    }
    return kExitOk;
  }
  if (model == nullptr) return kExitFailure;
  if (o.action == "reboot") {
    const dynamixel::Reply r = bus.Reboot(static_cast<std::uint8_t>(o.id));
    if (r.result != dynamixel::BusResult::kOk) return kExitFailure;
    std::printf("ID %d: rebooted\n", o.id);
    return kExitOk;
  }
  if (o.action == "set-id") {
    if (o.new_id < 0 || o.new_id > dynamixel::kMaxServoId) {
      return BadInput("--new-id: value '" + std::to_string(o.new_id) +
                      "' is not a servo ID 0..252");
    }
    const auto* reg = dynamixel::FindRegister(*model, dynamixel::Reg::kId);
    const std::array<std::uint8_t, 1> v = {static_cast<std::uint8_t>(o.new_id)};
    if (bus.Write(static_cast<std::uint8_t>(o.id), reg->address, v).result !=
        dynamixel::BusResult::kOk) {
      return kExitFailure;
    }
    dynamixel::PingInfo again;
    if (bus.Ping(static_cast<std::uint8_t>(o.new_id), &again).result != dynamixel::BusResult::kOk) {
      std::fprintf(stderr, "weaver servo: ID %d does not answer after set-id\n", o.new_id);
      return kExitFailure;
    }
    std::printf("ID %d -> %d\n", o.id, o.new_id);
    return kExitOk;
  }
  // read / write of a named register.
  const dynamixel::RegisterInfo* reg = dynamixel::FindRegister(*model, o.reg);
  if (reg == nullptr) {
    return BadInput("--register: '" + o.reg + "' is not a register of " + model->name +
                    " (protocol " + std::to_string(o.protocol) +
                    "); known: " + KnownRegisters(*model));
  }
  std::array<std::uint8_t, 4> raw{};
  if (o.action == "write") {
    if (!reg->writable) return BadInput("--register: '" + o.reg + "' is read-only");
    const std::uint32_t v = dynamixel::ValueToRaw(*reg, o.value);
    dynamixel::PutLe32(raw.data(), v);
    const dynamixel::Reply r =
        bus.Write(static_cast<std::uint8_t>(o.id), reg->address, std::span(raw).first(reg->size));
    if (r.result != dynamixel::BusResult::kOk) return kExitFailure;
  }
  const dynamixel::Reply r =
      bus.Read(static_cast<std::uint8_t>(o.id), reg->address, std::span(raw).first(reg->size));
  if (r.result != dynamixel::BusResult::kOk) return kExitFailure;
  std::uint32_t v = 0;
  for (int i = 0; i < reg->size; ++i)
    v |= static_cast<std::uint32_t>(raw[static_cast<std::size_t>(i)]) << (8 * i);
  const double value = dynamixel::RawToValue(*reg, v);
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"id", o.id},
                                       {"register", reg->name},
                                       {"address", reg->address},
                                       {"raw", v},
                                       {"value", value},
                                       {"unit", reg->unit}}
                            .dump()
                            .c_str());
  } else {
    std::printf("ID %d %s (address %d): raw %u = %g %s\n", o.id, reg->name, reg->address, v, value,
                reg->unit);
  }
  return kExitOk;
}

namespace {

// Applies the fault options of `weaver emulate` to the emulated servos.
void InjectFaults(const EmulateOptions& o, EmulatedRobot& emu) {
  auto apply = [&emu](const std::vector<int>& ids, const ServoFaultInjection& f) {
    for (int id : ids) {
      if (ServoChainEmulator* c = emu.ChainOf(static_cast<std::uint8_t>(id))) {
        c->SetFaults(static_cast<std::uint8_t>(id), f);
      }
    }
  };
  ServoFaultInjection drop;
  drop.drop_replies = true;
  apply(o.drop, drop);
  ServoFaultInjection corrupt;
  corrupt.corrupt_checksum = true;
  apply(o.corrupt, corrupt);
  ServoFaultInjection overload;
  overload.error_bits =
      o.protocol == 1 ? std::uint8_t{dynamixel::kV1Overload} : std::uint8_t{dynamixel::kHwOverload};
  apply(o.overload, overload);
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int EmulateCommand(const EmulateOptions& o, const RobotPlantFactory& make_plant) {
  if (o.servos < 1 || o.servos > dynamixel::kMaxServoId) {
    std::fprintf(stderr, "weaver emulate: --servos: value '%d' is not in 1..252\n", o.servos);
    return kExitBadInput;
  }
  if (o.buses < 1 || o.buses > 8) {
    std::fprintf(stderr, "weaver emulate: --buses: value '%d' is not in 1..8\n", o.buses);
    return kExitBadInput;
  }
  if (o.protocol != 1 && o.protocol != 2) {
    std::fprintf(stderr, "weaver emulate: --protocol: value '%d' is not 1 or 2\n", o.protocol);
    return kExitBadInput;
  }
  if (!(o.faults_after_s >= 0.0)) {
    std::fprintf(stderr, "weaver emulate: --faults-after: value '%g' is not >= 0\n",
                 o.faults_after_s);
    return kExitBadInput;
  }
  const bool simulated = !o.scenario.empty();
  if (simulated && (!make_plant || o.servos != 30 || o.buses != stack::kNumBuses)) {
    std::fprintf(stderr,
                 "weaver emulate: --scenario: value '%s' needs the wiring's 30 servos on 2 buses "
                 "(--servos 30 --buses 2)\n",
                 o.scenario.c_str());
    return kExitBadInput;
  }
  HardwareConfig hw = LoadHardwareConfig(o.hardware_config);
  hw.bus.protocol = o.protocol;
  const model::RobotConfig robot;
  // The simulator stands behind the wiring's servos and always feeds an IMU.
  const std::shared_ptr<RobotPlant> plant = simulated ? make_plant(o) : nullptr;
  std::unique_ptr<EmulatedRobot> emu =
      plant ? std::make_unique<EmulatedRobot>(hw, robot, true, plant)
            : std::make_unique<EmulatedRobot>(hw, robot, o.servos, o.buses, o.imu);
  if (plant) plant->Start(emu->imu());
  nlohmann::json devices;
  devices["protocol"] = o.protocol;
  devices["servos"] = o.servos;
  devices["buses"] = nlohmann::json::array();
  for (int b = 0; b < emu->num_buses(); ++b) devices["buses"].push_back(emu->chain(b).device());
  devices["imu"] = emu->imu() ? nlohmann::json(emu->imu()->device()) : nlohmann::json(nullptr);
  devices["model"] = plant ? plant->Describe()
                           : "first-order position lag 50 ms, current = (k_p e + tau_ext) / k_t";
  std::printf("%s\n", devices.dump().c_str());
  std::fflush(stdout);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const auto start = std::chrono::steady_clock::now();
  bool injected = false;
  while (!g_signalled) {
    if (!injected && SecondsSince(start) >= o.faults_after_s) {
      InjectFaults(o, *emu);
      injected = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (o.seconds > 0.0 && SecondsSince(start) > o.seconds) break;
  }
  std::uint64_t handled = 0;
  for (int b = 0; b < emu->num_buses(); ++b) handled += emu->chain(b).packets_handled();
  std::fprintf(stderr, "weaver emulate: handled %llu instruction packets\n",
               static_cast<unsigned long long>(handled));
  if (plant) std::fprintf(stderr, "weaver emulate: simulator %s\n", plant->Finish().c_str());
  return kExitOk;
}

int HardwareConfigCommand(const std::string& hardware_config) {
  const HardwareConfig hw = LoadHardwareConfig(hardware_config);
  std::printf("%s",
              ConfigToYaml(hw, "# Weaver hardware configuration (docs/hardware.md)\n").c_str());
  return kExitOk;
}

namespace {

class CommandSet : public Commands {
 public:
  CommandSet(CLI::App& app, RobotPlantFactory make_plant) : make_plant_(std::move(make_plant)) {
    servo_ = app.add_subcommand("servo", "talk to Dynamixel servos on one bus");
    servo_->add_option("action", servo_opts_.action, "scan | ping | read | write | set-id | reboot")
        ->required();
    servo_->add_option("--port", servo_opts_.port, "serial device of the bus")->required();
    servo_->add_option("--protocol", servo_opts_.protocol, "Dynamixel protocol (1 or 2)");
    servo_->add_option("--baud", servo_opts_.baud, "baud rate [bit/s]");
    servo_->add_option("--id", servo_opts_.id, "servo ID");
    servo_->add_option("--register", servo_opts_.reg, "register name (read, write)");
    servo_->add_option("--value", servo_opts_.value, "value in the register's unit (write)");
    servo_->add_option("--new-id", servo_opts_.new_id, "new ID (set-id)");
    servo_->add_option("--max-id", servo_opts_.max_id, "highest ID a scan tries");
    servo_->add_option("--timeout-ms", servo_opts_.timeout_ms, "reply latency allowed [ms]");
    servo_->add_flag("--json", servo_opts_.json, "machine-readable output");

    emulate_ = app.add_subcommand("emulate", "servo chains and an IMU on pseudo-terminals");
    emulate_->add_option("--servos", emulate_opts_.servos, "number of servos (IDs 1..N)");
    emulate_->add_option("--buses", emulate_opts_.buses, "number of buses");
    emulate_->add_flag("--imu", emulate_opts_.imu, "emulate the 3DM-GX3-25 too");
    emulate_->add_option("--protocol", emulate_opts_.protocol, "Dynamixel protocol (1 or 2)");
    emulate_->add_option("--hardware", emulate_opts_.hardware_config,
                         "hardware YAML (wiring, firmware)");
    emulate_->add_option("--seconds", emulate_opts_.seconds, "stop after this time (0: signal)");
    emulate_->add_option("--drop", emulate_opts_.drop, "IDs that never answer");
    emulate_->add_option("--corrupt", emulate_opts_.corrupt, "IDs that answer corrupt");
    emulate_->add_option("--overload", emulate_opts_.overload, "IDs that report overload");
    emulate_->add_option("--faults-after", emulate_opts_.faults_after_s,
                         "inject --drop/--corrupt/--overload this long after start-up [s]");
    emulate_->add_option("--scenario", emulate_opts_.scenario,
                         "put the MuJoCo simulation of the robot on this course behind the "
                         "emulated servos and IMU");
    emulate_->add_option("--seed", emulate_opts_.seed, "with --scenario: terrain draw and noise");
    emulate_->add_option("--config", emulate_opts_.config_path,
                         "with --scenario: weaver configuration of the simulator");
    emulate_->add_option("--set", emulate_opts_.overrides,
                         "with --scenario: override one config value, key.path=value");
    emulate_->add_option("--out", emulate_opts_.out_dir,
                         "with --scenario: write the ground truth to DIR/emulator.json");

    hw_config_ = app.add_subcommand("hardware-config", "print the resolved hardware configuration");
    hw_config_->add_option("--hardware", hw_config_path_, "hardware YAML file (strict)");
  }

  bool Run(int* exit_code) override {
    if (*servo_) {
      *exit_code = ServoCommand(servo_opts_);
      return true;
    }
    if (*emulate_) {
      *exit_code = EmulateCommand(emulate_opts_, make_plant_);
      return true;
    }
    if (*hw_config_) {
      *exit_code = HardwareConfigCommand(hw_config_path_);
      return true;
    }
    return false;
  }

 private:
  CLI::App* servo_ = nullptr;
  CLI::App* emulate_ = nullptr;
  CLI::App* hw_config_ = nullptr;
  std::string hw_config_path_;
  ServoOptions servo_opts_;
  EmulateOptions emulate_opts_;
  RobotPlantFactory make_plant_;
};

}  // namespace

std::unique_ptr<Commands> RegisterCommands(CLI::App& app, RobotPlantFactory make_plant) {
  return std::make_unique<CommandSet>(app, std::move(make_plant));
}

}  // namespace weaver::hardware
