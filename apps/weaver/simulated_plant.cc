#include "simulated_plant.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "weaver/experiments/text_file.h"
#include "weaver/experiments/weaver_config.h"
#include "weaver/hardware/hardware_config.h"
#include "weaver/hardware/imu_3dm_gx3.h"
#include "weaver/model/robot_model.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/terrain.h"
#include "weaver/sim/world.h"

namespace weaver::apps {
namespace {

using Clock = std::chrono::steady_clock;

// How a servo of the wiring maps onto a joint of the world.
struct ServoJoint {
  int joint = -1;  // JointIndex, -1: not a servo of the wiring
  double direction = 1.0;
  double zero_offset = 0.0;
};

// What the servo threads and the physics thread exchange (guarded by Plant::mutex_).
struct JointExchange {
  std::array<double, kNumJoints> goal{};         // joint frame [rad]
  std::array<bool, kNumJoints> torque_on{};      // host's Torque Enable
  std::array<double, kNumJoints> q{};            // joint frame [rad]
  std::array<double, kNumJoints> velocity{};     // [rad/s]
  std::array<double, kNumJoints> current{};      // [A]
  std::array<int, kNumJoints> overload_trips{};  // Overload errors raised in the physics
  std::array<int, kNumJoints> overload_reported{};
};

class Plant final : public hardware::RobotPlant {
 public:
  explicit Plant(const hardware::EmulateOptions& o)
      : options_(o),
        config_(experiments::LoadWeaverConfig(o.config_path, o.overrides)),
        hardware_(hardware::LoadHardwareConfig(o.hardware_config)),
        scenario_(sim::LoadScenario(o.scenario)),
        terrain_(sim::BuildTerrain(scenario_, 0.01, static_cast<std::uint32_t>(o.seed))),
        model_(config_.stack.robot, config_.camera) {
    // The emulator is the bus: the world's own bus model passes goals on every physics step.
    config_.sim.sensors.joints.rate = 1.0 / config_.sim.physics.timestep;
    config_.sim.sensors.joints.goal_latency = 0.0;
    // The robot's own safety sits it down on its belly: only a tilt counts as a fall here.
    config_.sim.fall.min_body_height = 0.0;
    world_ = std::make_unique<sim::World>(model_, config_.sim, terrain_, model_.camera(),
                                          static_cast<std::uint64_t>(o.seed));
    for (LegId leg : kAllLegs) {
      for (int j = 0; j < kJointsPerLeg; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        const int id = hardware_.wiring[leg].ids[jj];
        if (id >= 0 && id < static_cast<int>(by_id_.size())) {
          by_id_[static_cast<std::size_t>(id)] = {JointIndex(leg, static_cast<JointId>(j)),
                                                  hardware_.wiring[leg].direction[jj],
                                                  hardware_.wiring[leg].zero_offset[jj]};
        }
      }
    }
    const std::array<double, kNumJoints> q = world_->joint_positions();
    x_.q = q;
    x_.goal = q;
    start_ = world_->X_WB().translation();
  }

  ~Plant() override { StopThread(); }

  hardware::ServoPlantState Sample(std::uint8_t id, double q_goal, bool torque_on,
                                   double /*t*/) override {
    const ServoJoint& s = by_id_[id];
    hardware::ServoPlantState st;
    if (s.joint < 0) return st;
    const auto i = static_cast<std::size_t>(s.joint);
    std::lock_guard lock(mutex_);
    x_.goal[i] = s.zero_offset + s.direction * q_goal;
    x_.torque_on[i] = torque_on;
    st.q = s.direction * (x_.q[i] - s.zero_offset);
    st.velocity = s.direction * x_.velocity[i];
    st.current = s.direction * x_.current[i];
    // An Overload error is reported once per trip, so a reboot can clear it.
    if (x_.overload_trips[i] > x_.overload_reported[i]) {
      x_.overload_reported[i] = x_.overload_trips[i];
      st.overload = true;
    }
    return st;
  }

  double InitialPosition(std::uint8_t id) const override {
    const ServoJoint& s = by_id_[id];
    if (s.joint < 0) return 0.0;
    return s.direction * (x_.q[static_cast<std::size_t>(s.joint)] - s.zero_offset);
  }

  void Start(hardware::ImuEmulator* imu) override {
    imu_ = imu;
    FeedImu();
    thread_ = std::thread([this] { Run(); });
  }

  std::string Describe() const override {
    return "MuJoCo simulation of the robot on '" + scenario_.name + "' (seed " +
           std::to_string(options_.seed) +
           "): servos drive the simulated joints, the IMU reports the simulated sensor; "
           "physics paced to the wall clock, held still until every servo's torque is on";
  }

  std::string Finish() override {
    StopThread();
    const Vec3 p = world_->X_WB().translation();
    nlohmann::json j;
    j["scenario"] = scenario_.name;
    j["seed"] = options_.seed;
    j["outcome"] = !started_   ? "never started"
                   : diverged_ ? "diverged"
                   : fell_     ? "fell"
                               : "upright";
    j["sim_time_s"] = world_->time() - sim_start_;
    j["wall_time_s"] = wall_s_;
    j["real_time_factor"] = wall_s_ > 0.0 ? (world_->time() - sim_start_) / wall_s_ : 0.0;
    j["behind_real_time_max_s"] = behind_max_s_;
    j["start"] = {start_.x(), start_.y(), start_.z()};
    j["end"] = {p.x(), p.y(), p.z()};
    j["distance_m"] = p.x() - start_.x();
    j["body_height_m"] = world_->body_height();
    j["tilt_rad"] = std::acos(std::clamp(world_->X_WB().linear()(2, 2), -1.0, 1.0));
    j["torque_on_servos"] = [&] {
      std::lock_guard lock(mutex_);
      int n = 0;
      for (bool on : x_.torque_on) n += on ? 1 : 0;
      return n;
    }();
    j["course_length_m"] = terrain_.length();
    j["path_length_m"] = path_length_;
    j["overload_trips"] = [&] {
      std::lock_guard lock(mutex_);  // the servo threads still run
      int n = 0;
      for (int k : x_.overload_trips) n += k;
      return n;
    }();
    j["ground_truth"] = truth_;  // [t, x, y, z] at 4 Hz of simulated time
    j["approximations"] = {
        "the world's servo bus model is bypassed: the emulator is the bus, goals act at the next "
        "physics step",
        "the robot is held still in its standing pose until every servo's torque is on",
        "a fall is a tilt beyond sim.fall.max_tilt only (sitting down on the belly is none); a "
        "fallen robot is frozen where it fell"};
    const std::string text = j.dump();
    if (!options_.out_dir.empty()) {
      std::filesystem::create_directories(options_.out_dir);
      experiments::WriteAtomically(std::filesystem::path(options_.out_dir) / "emulator.json",
                                   j.dump(2) + "\n");
    }
    nlohmann::json brief = j;
    brief.erase("ground_truth");
    return brief.dump();
  }

 private:
  void StopThread() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  void FeedImu() {
    if (imu_ == nullptr) return;
    const sim::ImuReading& r = world_->readings().imu;
    stack::ImuSample sample;
    sample.q_WI = r.q_WI;
    sample.omega_I = r.omega_WI_I;
    sample.f_I = r.f_I;
    imu_->SetSample(sample);
  }

  bool AllTorqueOn() {
    std::lock_guard lock(mutex_);
    for (bool on : x_.torque_on) {
      if (!on) return false;
    }
    return true;
  }

  void Run() {
    const double period = world_->control_period();
    Clock::time_point wall0;
    std::array<bool, kNumJoints> torque_applied{};
    torque_applied.fill(true);  // the world's servos start enabled
    std::array<double, kNumJoints> goal{};
    std::array<bool, kNumJoints> torque{};
    double next_truth = 0.0;
    Vec3 last = start_;
    while (!stop_) {
      if (!started_) {
        if (!AllTorqueOn()) {
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
          continue;
        }
        started_ = true;
        wall0 = Clock::now();
        sim_start_ = world_->time();
      }
      const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
      const double sim = world_->time() - sim_start_;
      if (sim > wall) {
        std::this_thread::sleep_for(std::chrono::duration<double>(sim - wall));
        continue;
      }
      behind_max_s_ = std::max(behind_max_s_, wall - sim - period);
      wall_s_ = wall;
      if (fell_ || diverged_) {  // a fallen robot lies still; the clock goes on
        sim_start_ -= period;
        continue;
      }
      {
        std::lock_guard lock(mutex_);
        goal = x_.goal;
        torque = x_.torque_on;
      }
      for (int i = 0; i < kNumJoints; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (torque[k] != torque_applied[k]) {
          torque[k] ? world_->EnableServoTorque(i) : world_->DisableServoTorque(i);
          torque_applied[k] = torque[k];
        }
      }
      const std::array<bool, kNumJoints> was_overloaded = Overloaded();
      world_->SetJointGoals(goal);
      const sim::StepStatus status = world_->Step();
      fell_ = status == sim::StepStatus::kFallen;
      diverged_ = status == sim::StepStatus::kDiverged;
      Publish(was_overloaded, period);
      FeedImu();
      const Vec3 p = world_->X_WB().translation();
      path_length_ += (p - last).head<2>().norm();
      last = p;
      if (world_->time() - sim_start_ >= next_truth) {
        next_truth += 1.0 / config_.sim.sensors.ground_truth_rate;
        truth_.push_back({world_->time() - sim_start_, p.x(), p.y(), p.z()});
      }
    }
  }

  std::array<bool, kNumJoints> Overloaded() const {
    std::array<bool, kNumJoints> o{};
    for (std::size_t i = 0; i < o.size(); ++i) o[i] = world_->servo_states()[i].overloaded;
    return o;
  }

  void Publish(const std::array<bool, kNumJoints>& was_overloaded, double period) {
    const std::array<double, kNumJoints> q = world_->joint_positions();
    const std::array<bool, kNumJoints> overloaded = Overloaded();
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < q.size(); ++i) {
      x_.velocity[i] = (q[i] - x_.q[i]) / period;
      x_.q[i] = q[i];
      x_.current[i] = world_->servo_outputs()[i].current;
      if (overloaded[i] && !was_overloaded[i]) ++x_.overload_trips[i];
    }
  }

  hardware::EmulateOptions options_;
  experiments::WeaverConfig config_;
  hardware::HardwareConfig hardware_;
  sim::Scenario scenario_;
  sim::Terrain terrain_;
  model::RobotModel model_;
  std::unique_ptr<sim::World> world_;  // physics thread only, once started
  std::array<ServoJoint, 256> by_id_{};
  hardware::ImuEmulator* imu_ = nullptr;

  std::mutex mutex_;
  JointExchange x_;

  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> started_{false};
  bool fell_ = false;
  bool diverged_ = false;
  double sim_start_ = 0.0;
  double wall_s_ = 0.0;
  double behind_max_s_ = 0.0;
  double path_length_ = 0.0;
  Vec3 start_ = Vec3::Zero();
  std::vector<std::array<double, 4>> truth_;
};

}  // namespace

std::shared_ptr<hardware::RobotPlant> MakeSimulatedPlant(const hardware::EmulateOptions& options) {
  return std::make_shared<Plant>(options);
}

}  // namespace weaver::apps
