#include "weaver/sim/stone_sleep.h"

#include <mujoco/mujoco.h>

#include <cmath>

namespace weaver::sim {

StoneSleep::StoneSleep(const mjModel* m, int robot_root, const StoneSleepConfig& config)
    : config_(config) {
  if (!config_.enabled) return;
  // Loose stones: bodies of their own (not the robot's subtree) on a free joint, one geom.
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_rootid[b] == robot_root || m->body_jntnum[b] != 1 || m->body_geomnum[b] != 1)
      continue;
    const int j = m->body_jntadr[b];
    if (m->jnt_type[j] != mjJNT_FREE) continue;
    const int g = m->body_geomadr[b];
    stone_body_.push_back(b);
    stone_geom_.push_back(g);
    stone_rbound_.push_back(m->geom_rbound[g]);
    stone_dof_.push_back(m->jnt_dofadr[j]);
    stone_qpos_.push_back(m->jnt_qposadr[j]);
    contype_.push_back(m->geom_contype[g]);
    conaffinity_.push_back(m->geom_conaffinity[g]);
    mass_.push_back(m->body_mass[b]);
  }
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->body_rootid[m->geom_bodyid[g]] != robot_root) continue;
    robot_geoms_.push_back(g);
    robot_rbound_.push_back(m->geom_rbound[g]);
  }
  const std::size_t n = stone_body_.size();
  rest_s_.assign(n, 0.0);
  held_qpos_.assign(7 * n, 0.0);
  asleep_.assign(n, 0);
  near_robot_.assign(n, 0);
  group_.assign(n, 0);
  group_ready_.assign(n, 0);
  counters_.stones = static_cast<int>(n);
}

void StoneSleep::HoldSleeping(mjData* d) const {
  // Weight carried and velocity zero: mj_step leaves the pose as it is; the pose is rewritten
  // as well so that not even rounding moves it.
  for (std::size_t k = 0; k < stone_body_.size(); ++k) {
    if (asleep_[k] == 0) continue;
    mju_zero(d->qvel + stone_dof_[k], 6);
    mju_copy(d->qpos + stone_qpos_[k], held_qpos_.data() + 7 * k, 7);
  }
}

bool StoneSleep::Near(const mjData* d, int k, int geom, double rbound) const {
  const auto i = static_cast<std::size_t>(k);
  const double* a = d->geom_xpos + 3 * stone_geom_[i];
  const double* b = d->geom_xpos + 3 * geom;
  const double reach = stone_rbound_[i] + rbound + config_.wake_margin;
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz < reach * reach;
}

bool StoneSleep::NearRobot(const mjData* d, int k) const {
  for (std::size_t r = 0; r < robot_geoms_.size(); ++r) {
    if (Near(d, k, robot_geoms_[r], robot_rbound_[r])) return true;
  }
  return false;
}

void StoneSleep::Sleep(mjModel* m, mjData* d, int k) {
  const auto i = static_cast<std::size_t>(k);
  const int g = stone_geom_[i];
  m->geom_contype[g] = 0;
  m->geom_conaffinity[g] = 0;
  double* f = d->xfrc_applied + 6 * stone_body_[i];
  mju_zero(f, 6);
  // Against gravity, at the centre of mass (where xfrc_applied acts).
  for (int a = 0; a < 3; ++a) f[a] = -mass_[i] * m->opt.gravity[a];
  mju_copy(held_qpos_.data() + 7 * i, d->qpos + stone_qpos_[i], 7);
  mju_zero(d->qvel + stone_dof_[i], 6);
  asleep_[i] = 1;
  ++counters_.sleeps;
  ++counters_.asleep;
}

void StoneSleep::Wake(mjModel* m, mjData* d, int k) {
  const auto i = static_cast<std::size_t>(k);
  const int g = stone_geom_[i];
  m->geom_contype[g] = contype_[i];
  m->geom_conaffinity[g] = conaffinity_[i];
  mju_zero(d->xfrc_applied + 6 * stone_body_[i], 6);
  asleep_[i] = 0;
  rest_s_[i] = 0.0;
  ++counters_.wakes;
  --counters_.asleep;
}

int StoneSleep::Find(int k) {
  auto i = static_cast<std::size_t>(k);
  while (group_[i] != static_cast<int>(i)) {
    group_[i] = group_[static_cast<std::size_t>(group_[i])];
    i = static_cast<std::size_t>(group_[i]);
  }
  return static_cast<int>(i);
}

void StoneSleep::Update(mjModel* m, mjData* d, double dt) {
  const int n = static_cast<int>(stone_body_.size());
  if (n == 0) return;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    near_robot_[i] = NearRobot(d, k) ? 1 : 0;
    if (asleep_[i] != 0) {
      counters_.asleep_stone_s += dt;
      continue;
    }
    counters_.awake_stone_s += dt;
    const double* v = d->qvel + stone_dof_[i];
    const bool resting = mju_norm3(v) < config_.speed && mju_norm3(v + 3) < config_.angular_speed;
    rest_s_[i] = resting ? rest_s_[i] + dt : 0.0;
  }

  // Waking: near the robot, or near an awake stone, until no more wake.
  for (bool woke = true; woke;) {
    woke = false;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (asleep_[i] == 0) continue;
      bool wake = near_robot_[i] != 0;
      for (int o = 0; o < n && !wake; ++o) {
        const auto j = static_cast<std::size_t>(o);
        wake = o != k && asleep_[j] == 0 && Near(d, k, stone_geom_[j], stone_rbound_[j]);
      }
      if (wake) {
        Wake(m, d, k);
        woke = true;
      }
    }
  }

  // Falling asleep: groups of awake stones near each other, all rested, none near the robot.
  for (int k = 0; k < n; ++k) group_[static_cast<std::size_t>(k)] = k;
  for (int k = 0; k < n; ++k) {
    if (asleep_[static_cast<std::size_t>(k)] != 0) continue;
    for (int o = k + 1; o < n; ++o) {
      const auto j = static_cast<std::size_t>(o);
      if (asleep_[j] == 0 && Near(d, k, stone_geom_[j], stone_rbound_[j])) {
        group_[static_cast<std::size_t>(Find(o))] = Find(k);
      }
    }
  }
  for (int k = 0; k < n; ++k) group_ready_[static_cast<std::size_t>(k)] = 1;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (asleep_[i] != 0) continue;
    if (near_robot_[i] != 0 || rest_s_[i] < config_.time) {
      group_ready_[static_cast<std::size_t>(Find(k))] = 0;
    }
  }
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (asleep_[i] == 0 && group_ready_[static_cast<std::size_t>(Find(k))] != 0) Sleep(m, d, k);
  }
}

}  // namespace weaver::sim
