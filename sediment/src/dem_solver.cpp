// DemSolver: set-up, time step, stepping, sleeping and diagnostics. The neighbour list, the
// contact forces and the coupling/restart hooks are in dem_neighbours.cpp, dem_forces.cpp and
// dem_restart.cpp.
#include "scour/sediment/dem_solver.hpp"

#include "dem_internal.hpp"
#include "scour/core/constants.hpp"
#include "scour/core/param.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace scour::sediment {

using detail::kParallelMin;
void SleepParams::validate() const {
  // Not case keys: the DEM's own settings, checked here only.
  using core::require;
  require(speed > 0.0, "sleep.speed", speed, "> 0 m/s");
  require(time > 0.0, "sleep.time", time, "> 0 s");
  require(wake_speed >= speed, "sleep.wake_speed", wake_speed, ">= sleep.speed");
  require(wake_force > 0.0, "sleep.wake_force", wake_force, "> 0");
  require(check_interval >= 1, "sleep.check_interval", check_interval, ">= 1");
}

void NeighbourParams::validate() const {
  core::require(skin > 0.0 && skin <= 2.0, "neighbours.skin", skin, "(0, 2]");
}

template <int D>
DemSolver<D>::DemSolver(Grains<D> grains, ContactParams contact, SleepParams sleep,
                        NeighbourParams neighbours)
    : g_(std::move(grains)), cp_(contact), sp_(sleep), np_(neighbours) {
  cp_.validate();
  sp_.validate();
  np_.validate();
  resize_per_grain();
}

template <int D>
void DemSolver<D>::resize_per_grain() {
  const std::size_t n = g_.size();
  force_.resize(n, V::Zero());
  torque_.resize(n, W::Zero());
  x_ref_.resize(n, V::Zero());
  vp_.resize(n, V::Zero());
  wp_.resize(n, W::Zero());
  slow_time_.resize(n, 0.0);
  ext_at_sleep_.resize(n, V::Zero());
  ext_f_last_.resize(n, V::Zero());
  ext_t_last_.resize(n, W::Zero());
  g_.sleeping.resize(n, 0);
}

template <int D>
void DemSolver<D>::grains_changed() {
  resize_per_grain();
  need_rebuild_ = true;
  forces_valid_ = false;
}

template <int D>
std::size_t DemSolver<D>::add_wall(const Wall<D>& w) {
  walls_.push_back(w);
  need_rebuild_ = true;
  forces_valid_ = false;
  return walls_.size() - 1;
}

template <int D>
void DemSolver<D>::set_wall_active(std::size_t wall, bool active) {
  if (wall >= walls_.size()) throw std::out_of_range("wall index out of range");
  walls_[wall].active = active;
  wake_all();
  need_rebuild_ = true;
}

// ---- time step ------------------------------------------------------------------

template <int D>
double DemSolver<D>::contact_duration() const {
  double m = g_.min_mobile_mass();
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < g_.size(); ++i) {
    if (!g_.fixed[i]) d = std::min(d, g_.diameter[i]);
  }
  if (!std::isfinite(m)) return std::numeric_limits<double>::infinity();
  const double m_eff = 0.5 * m;  // two of the lightest grains: the shortest contact
  if (cp_.normal == NormalLaw::linear) {
    return linear_contact_duration(cp_.stiffness, m_eff, cp_.restitution);
  }
  return hertz_contact_duration(effective_youngs_modulus(cp_.youngs_modulus, cp_.poisson_ratio),
                                0.25 * d, m_eff, cp_.impact_velocity);
}

template <int D>
double DemSolver<D>::stable_dt() const {
  return contact_duration() / cp_.dt_fraction;
}

template <int D>
void DemSolver<D>::set_dt(double dt) {
  core::require(dt >= 0.0 && std::isfinite(dt), "dt", dt, ">= 0 s");
  dt_override_ = dt;
}

template <int D>
double DemSolver<D>::dt() const {
  return dt_override_ > 0.0 ? dt_override_ : stable_dt();
}

// ---- stepping -------------------------------------------------------------------

template <int D>
void DemSolver<D>::prepare(const V& gravity, const ExternalLoad<D>& load) {
  if (!load.force.empty() && load.force.size() != g_.size()) {
    throw std::invalid_argument("external force has " + std::to_string(load.force.size()) +
                                " entries, expected one per grain (" +
                                std::to_string(g_.size()) + ")");
  }
  if (!load.torque.empty() && load.torque.size() != g_.size()) {
    throw std::invalid_argument("external torque has " + std::to_string(load.torque.size()) +
                                " entries, expected one per grain (" +
                                std::to_string(g_.size()) + ")");
  }
  if (have_gravity_ && gravity != last_gravity_) {
    wake_all();  // every sleeper was balanced against the old gravity
  }
  have_gravity_ = true;
  last_gravity_ = gravity;
  if (need_rebuild_) rebuild();
  if (!forces_valid_) {
    for (std::size_t i = 0; i < g_.size(); ++i) {
      vp_[i] = g_.velocity[i];
      wp_[i] = g_.omega[i];
    }
    compute_forces(gravity, load, 0.0);
    forces_valid_ = true;
  } else if (had_load_ || !load.force.empty() || !load.torque.empty()) {
    // the load may have changed since the forces were gathered: swap it in
    const long ng = static_cast<long>(active_grains_.size());
    for (long k = 0; k < ng; ++k) {
      const int i = active_grains_[k];
      const V fe = load.force.empty() ? V(V::Zero()) : load.force[i];
      const W te = load.torque.empty() ? W(W::Zero()) : load.torque[i];
      force_[i] += fe - ext_f_last_[i];
      torque_[i] += te - ext_t_last_[i];
      ext_f_last_[i] = fe;
      ext_t_last_[i] = te;
    }
    had_load_ = !load.force.empty() || !load.torque.empty();
  }
}

template <int D>
void DemSolver<D>::step(const V& gravity, const ExternalLoad<D>& load) {
  prepare(gravity, load);
  const double dt = this->dt();
  const double h = 0.5 * dt;
  const long ng = static_cast<long>(active_grains_.size());
  double max_d2 = 0.0;
  // velocity Verlet: half kick, drift
#pragma omp parallel for schedule(static) reduction(max : max_d2) if (ng > kParallelMin)
  for (long k = 0; k < ng; ++k) {
    const int i = active_grains_[k];
    g_.velocity[i] += (h / g_.mass[i]) * force_[i];
    g_.omega[i] += (h / g_.inertia[i]) * torque_[i];
    g_.position[i] += dt * g_.velocity[i];
    // end-of-step velocity predicted with the old force, for the dashpots (keeps the
    // damping second-order accurate; docs/dem.md §3)
    vp_[i] = g_.velocity[i] + (h / g_.mass[i]) * force_[i];
    wp_[i] = g_.omega[i] + (h / g_.inertia[i]) * torque_[i];
    max_d2 = std::max(max_d2, (g_.position[i] - x_ref_[i]).squaredNorm());
  }
  if (max_d2 > 0.25 * skin_ * skin_) {
    rebuild();
  }
  compute_forces(gravity, load, dt);
  forces_valid_ = true;
  // second half kick, and the rest detector
  const double vs2 = sp_.speed * sp_.speed;
#pragma omp parallel for schedule(static) if (ng > kParallelMin)
  for (long k = 0; k < ng; ++k) {
    const int i = active_grains_[k];
    g_.velocity[i] += (h / g_.mass[i]) * force_[i];
    g_.omega[i] += (h / g_.inertia[i]) * torque_[i];
    const double r = 0.5 * g_.diameter[i];
    const bool slow =
        g_.velocity[i].squaredNorm() < vs2 && g_.omega[i].squaredNorm() * r * r < vs2;
    slow_time_[i] = slow ? slow_time_[i] + dt : 0.0;
  }
  time_ += dt;
  ++steps_;
  if (sp_.enabled) {
    wake_checks(gravity, load);
    if (steps_ % static_cast<std::uint64_t>(sp_.check_interval) == 0) sleep_checks(load);
  }
}

template <int D>
int DemSolver<D>::advance(double dt_total, const V& gravity, const ExternalLoad<D>& load) {
  core::require(dt_total >= 0.0 && std::isfinite(dt_total), "dt_total", dt_total, ">= 0 s");
  if (dt_total == 0.0) return 0;
  prepare(gravity, load);
  // a sleeper whose external force changed noticeably is no longer in balance
  if (sp_.enabled && !load.force.empty()) {
    const double g = gravity.norm();
    for (std::size_t i = 0; i < g_.size(); ++i) {
      if (!g_.sleeping[i]) continue;
      const double tol = sp_.wake_force * g_.mass[i] * (g > 0.0 ? g : core::kGravity);
      if ((load.force[i] - ext_at_sleep_[i]).squaredNorm() > tol * tol) activate(static_cast<int>(i), gravity, load);
    }
  }
  const double base = this->dt();
  const int n = std::max(1, static_cast<int>(std::ceil(dt_total / base - 1e-9)));
  const double saved = dt_override_;
  dt_override_ = dt_total / n;
  for (int s = 0; s < n; ++s) step(gravity, load);
  dt_override_ = saved;
  return n;
}

// ---- sleeping -------------------------------------------------------------------

template <int D>
void DemSolver<D>::activate(int i, const V& gravity, const ExternalLoad<D>& load) {
  if (!g_.sleeping[i]) return;
  g_.sleeping[i] = 0;
  slow_time_[i] = 0.0;
  active_grains_.push_back(i);
  for (int k = pair_start_[i]; k < pair_start_[i + 1]; ++k) {
    const int pk = pair_list_[k];
    Pair& p = pairs_[pk];
    const int j = p.i == i ? p.j : p.i;
    if (awake(j)) continue;  // already active (and evaluated this step)
    active_pairs_.push_back(pk);
    evaluate_pair(p, 0.0);
    if (g_.sleeping[j]) mixed_pairs_.push_back(pk);
  }
  for (int k = wall_start_[i]; k < wall_start_[i + 1]; ++k) {
    active_wall_pairs_.push_back(k);
    evaluate_wall_pair(wall_pairs_[k], 0.0);
  }
  gather(i, gravity, load);
}

template <int D>
void DemSolver<D>::wake_checks(const V& gravity, const ExternalLoad<D>& load) {
  to_change_.clear();
  const double ws2 = sp_.wake_speed * sp_.wake_speed;
  for (int k : mixed_pairs_) {
    const Pair& p = pairs_[k];
    if (!p.touching) continue;
    int s, a;
    if (g_.sleeping[p.i] && awake(p.j)) {
      s = p.i;
      a = p.j;
    } else if (g_.sleeping[p.j] && awake(p.i)) {
      s = p.j;
      a = p.i;
    } else {
      continue;
    }
    const double r = 0.5 * g_.diameter[a];
    if (g_.velocity[a].squaredNorm() > ws2 || g_.omega[a].squaredNorm() * r * r > ws2) {
      to_change_.push_back(s);
    }
  }
  for (int s : to_change_) activate(s, gravity, load);
}

template <int D>
void DemSolver<D>::sleep_checks(const ExternalLoad<D>& load) {
  to_change_.clear();
  const double t = sp_.time;
  for (int i : active_grains_) {
    if (slow_time_[i] < t) continue;
    bool ok = true;
    for (int k = pair_start_[i]; k < pair_start_[i + 1] && ok; ++k) {
      const Pair& p = pairs_[pair_list_[k]];
      if (!p.touching) continue;
      const int j = p.i == i ? p.j : p.i;
      if (!(g_.fixed[j] || g_.sleeping[j] || slow_time_[j] >= t)) ok = false;
    }
    if (ok) to_change_.push_back(i);
  }
  if (to_change_.empty()) return;
  for (int i : to_change_) {
    g_.sleeping[i] = 1;
    g_.velocity[i].setZero();
    g_.omega[i].setZero();
    vp_[i].setZero();
    wp_[i].setZero();
    ext_at_sleep_[i] = load.force.empty() ? V(V::Zero()) : load.force[i];
  }
  rebuild_active_filtered();
}

template <int D>
void DemSolver<D>::wake(std::size_t grain) {
  if (grain >= g_.size()) throw std::out_of_range("grain index out of range");
  if (!g_.sleeping[grain]) return;
  g_.sleeping[grain] = 0;
  slow_time_[grain] = 0.0;
  rebuild_active_full();
  forces_valid_ = false;
}

template <int D>
void DemSolver<D>::wake_all() {
  bool any = false;
  for (std::size_t i = 0; i < g_.size(); ++i) {
    if (g_.sleeping[i]) {
      g_.sleeping[i] = 0;
      slow_time_[i] = 0.0;
      any = true;
    }
  }
  if (any) {
    rebuild_active_full();
    forces_valid_ = false;
  }
}

// ---- diagnostics ----------------------------------------------------------------

template <int D>
double DemSolver<D>::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < g_.size(); ++i) {
    if (g_.fixed[i]) continue;
    e += 0.5 * g_.mass[i] * g_.velocity[i].squaredNorm() +
         0.5 * g_.inertia[i] * g_.omega[i].squaredNorm();
  }
  return e;
}

template <int D>
std::size_t DemSolver<D>::contact_count() const {
  std::size_t c = 0;
  for (const Pair& p : pairs_) c += p.touching;
  for (const WallPair& q : wall_pairs_) c += q.touching;
  return c;
}

template <int D>
std::optional<ContactHistory<D>> DemSolver<D>::history(std::int64_t a, std::int64_t b) const {
  for (const Pair& p : pairs_) {
    if (!p.touching) continue;
    const std::int64_t ia = g_.id[p.i], ib = g_.id[p.j];
    if (ia == a && ib == b) return p.h;
    if (ia == b && ib == a) {
      ContactHistory<D> h = p.h;
      h.slip = -h.slip;
      h.roll = -h.roll;
      return h;
    }
  }
  return std::nullopt;
}

template class DemSolver<2>;
template class DemSolver<3>;

}  // namespace scour::sediment
