#include "weaver/sim/diagnostics.h"

#include <algorithm>
#include <cmath>

#include "weaver/sim/world.h"

namespace weaver::sim {

Diagnostics::Diagnostics(const Terrain& terrain) : terrain_(&terrain) {
  for (const SegmentInfo& s : terrain.segments) {
    segments_.push_back({});
    segments_.back().name = s.name;
  }
  total_.name = "total";
  was_overloaded_.assign(kNumJoints, false);
  for (LegId leg : kAllLegs) {
    was_stance_[leg] = true;
    lost_since_[leg] = -1.0;
  }
}

void Diagnostics::Add(int segment, const SegmentDiagnostics& d) {
  auto add = [&d](SegmentDiagnostics& s) {
    s.toe_strikes += d.toe_strikes;
    s.stumbles += d.stumbles;
    s.stance_slip_m += d.stance_slip_m;
    s.stance_time_s += d.stance_time_s;
    s.stance_phase_s += d.stance_phase_s;
    s.load_ns += d.load_ns;
    s.friction_load_ns += d.friction_load_ns;
    s.edge_load_ns += d.edge_load_ns;
    s.edge_slip_m += d.edge_slip_m;
    s.swing_phase_s += d.swing_phase_s;
    s.late_liftoff_s += d.late_liftoff_s;
    s.early_touchdown_s += d.early_touchdown_s;
    s.late_touchdown_s += d.late_touchdown_s;
    s.early_liftoff_s += d.early_liftoff_s;
    s.torque_limit_s += d.torque_limit_s;
    s.servo_time_s += d.servo_time_s;
    s.torque_sq_s += d.torque_sq_s;
    for (std::size_t j = 0; j < kJointsPerLeg; ++j) {
      s.torque_abs_s_by_type[j] += d.torque_abs_s_by_type[j];
      s.torque_sq_s_by_type[j] += d.torque_sq_s_by_type[j];
      s.torque_peak_by_type[j] = std::max(s.torque_peak_by_type[j], d.torque_peak_by_type[j]);
    }
    s.overload_trips += d.overload_trips;
    s.time_s += d.time_s;
    s.distance_m += d.distance_m;
    s.nominal_distance_m += d.nominal_distance_m;
  };
  add(total_);
  if (segment >= 0 && segment < static_cast<int>(segments_.size())) {
    add(segments_[static_cast<std::size_t>(segment)]);
  }
}

void Diagnostics::Update(const World& world, const DiagnosticsInput& input, double dt) {
  const double x = world.X_WB().translation().x();
  if (!started_) {
    last_x_ = x;
    started_ = true;
  }
  time_ += dt;
  SegmentDiagnostics d;
  d.time_s = dt;
  d.distance_m = x - last_x_;
  last_x_ = x;
  d.nominal_distance_m = input.nominal_speed * dt;

  const PerLeg<FootContact> contacts = world.foot_contacts();
  const PerLeg<Vec3> v_WF = world.foot_velocities();
  const double f = input.f_stride > 0.0 ? input.f_stride : 1.0;
  const double t_stance = input.duty_factor / f;
  const double t_swing = (1.0 - input.duty_factor) / f;
  for (LegId leg : kAllLegs) {
    const bool stance = input.stance[leg];
    const bool contact = contacts[leg].in_contact;
    if (stance != was_stance_[leg]) {
      phase_start_[leg] = time_;
      lost_since_[leg] = -1.0;
      stumbling_[leg] = false;
      supported_[leg] = false;
    }
    const double elapsed = time_ - phase_start_[leg];
    if (!stance) {
      d.swing_phase_s += dt;
      if (contact) (elapsed < 0.5 * t_swing ? d.late_liftoff_s : d.early_touchdown_s) += dt;
      // A contact onset early in the swing: the foot hit something on its way.
      if (contact && !was_contact_[leg] && elapsed < kToeStrikeSwingShare * t_swing) {
        ++d.toe_strikes;
      }
    } else {
      d.stance_phase_s += dt;
      if (!contact) (elapsed < 0.5 * t_stance ? d.late_touchdown_s : d.early_liftoff_s) += dt;
      if (contact) {
        const double slip = v_WF[leg].head<2>().norm() * dt;
        const FootContact& foot = contacts[leg];
        d.stance_slip_m += slip;
        d.stance_time_s += dt;
        d.load_ns += foot.f_normal * dt;
        d.friction_load_ns += foot.f_t_over_mu * dt;
        if (foot.friction_use() >= kConeEdgeUse) {
          d.edge_load_ns += foot.f_normal * dt;
          d.edge_slip_m += slip;
        }
        lost_since_[leg] = -1.0;
        supported_[leg] = true;
      } else if (supported_[leg] && elapsed > kStumbleStanceShare * t_stance) {
        if (lost_since_[leg] < 0.0) lost_since_[leg] = time_;
        if (!stumbling_[leg] && time_ - lost_since_[leg] >= kStumbleLossTime - 1e-9) {
          ++d.stumbles;
          stumbling_[leg] = true;
        }
      }
    }
    was_stance_[leg] = stance;
    was_contact_[leg] = contact;
  }

  const auto& outputs = world.servo_outputs();
  const auto& states = world.servo_states();
  for (std::size_t i = 0; i < kNumJoints; ++i) {
    const double tau = outputs[i].torque;
    d.torque_sq_s += tau * tau * dt;
    // JointIndex is leg-major: i % kJointsPerLeg is the joint type.
    const std::size_t type = i % kJointsPerLeg;
    d.torque_abs_s_by_type[type] += std::abs(tau) * dt;
    d.torque_sq_s_by_type[type] += tau * tau * dt;
    d.torque_peak_by_type[type] = std::max(d.torque_peak_by_type[type], std::abs(tau));
    if (outputs[i].limited) {
      d.torque_limit_s += dt;
      limit_s_[i] += dt;
    }
    if (states[i].overloaded && !was_overloaded_[i]) {
      ++d.overload_trips;
      ++trips_[i];
    }
    was_overloaded_[i] = states[i].overloaded;
  }
  d.servo_time_s = dt * kNumJoints;
  Add(terrain_->SegmentAt(x), d);
}

}  // namespace weaver::sim
