// DemSolver: contact forces of grain pairs and grain-wall pairs, gathered per grain.
#include "scour/sediment/dem_solver.hpp"

#include "dem_internal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace scour::sediment {

using detail::kParallelMin;

// ---- forces ---------------------------------------------------------------------

template <int D>
void DemSolver<D>::evaluate_pair(Pair& p, double hist_dt) {
  with_normal_law(cp_.normal, [&](auto law) { evaluate_pair_with<decltype(law)>(p, hist_dt); });
}

template <int D>
void DemSolver<D>::evaluate_wall_pair(WallPair& q, double hist_dt) {
  with_normal_law(cp_.normal, [&](auto law) { evaluate_wall_pair_with<decltype(law)>(q, hist_dt); });
}

template <int D>
template <class Normal>
void DemSolver<D>::evaluate_pair_with(Pair& p, double hist_dt) {
  const V d = g_.position[p.i] - g_.position[p.j];
  const double ri = 0.5 * g_.diameter[p.i], rj = 0.5 * g_.diameter[p.j];
  const double sum = ri + rj;
  const double dist2 = d.squaredNorm();
  if (dist2 >= sum * sum) {
    p.touching = 0;
    p.h = ContactHistory<D>{};
    p.f.setZero();
    p.ti.setZero();
    p.tj.setZero();
    return;
  }
  const double dist = std::sqrt(dist2);
  ContactKinematics<D> k;
  k.n = dist > 1e-12 * sum ? V(d / dist) : V(V::UnitX());
  k.overlap = sum - dist;
  k.arm_i = ri - 0.5 * k.overlap;
  k.arm_j = rj - 0.5 * k.overlap;
  {
    const W& wi = g_.omega[p.i];
    const W& wj = g_.omega[p.j];
    k.v_inc = g_.velocity[p.i] - g_.velocity[p.j] -
              spin_cross<D>(W(k.arm_i * wi + k.arm_j * wj), k.n);
    k.w_inc = wi - wj;
  }
  {
    const W& wi = wp_[p.i];
    const W& wj = wp_[p.j];
    k.v_rel = vp_[p.i] - vp_[p.j] - spin_cross<D>(W(k.arm_i * wi + k.arm_j * wj), k.n);
    k.w_rel = wi - wj;
  }
  const ContactForce<D> cf = contact_force<D, Normal>(cp_, consts_[static_cast<std::size_t>(p.c)], k, hist_dt, p.h);
  p.touching = 1;
  p.f = cf.force_i;
  p.ti = cf.torque_i;
  p.tj = cf.torque_j;
}

template <int D>
template <class Normal>
void DemSolver<D>::evaluate_wall_pair_with(WallPair& q, double hist_dt) {
  const Wall<D>& wall = walls_[q.w];
  const double r = 0.5 * g_.diameter[q.i];
  ContactKinematics<D> k;
  const double dist = wall.active ? wall.distance(g_.position[q.i], k.n)
                                  : std::numeric_limits<double>::infinity();
  if (dist >= r) {
    q.touching = 0;
    q.h = ContactHistory<D>{};
    q.f.setZero();
    q.t.setZero();
    return;
  }
  k.overlap = r - dist;
  k.arm_i = std::max(dist, 0.0);
  k.arm_j = 0.0;
  const W& w = g_.omega[q.i];
  k.v_inc = g_.velocity[q.i] - spin_cross<D>(W(k.arm_i * w), k.n);
  k.w_inc = w;
  k.v_rel = vp_[q.i] - spin_cross<D>(W(k.arm_i * wp_[q.i]), k.n);
  k.w_rel = wp_[q.i];
  const ContactForce<D> cf = contact_force<D, Normal>(cp_, consts_[static_cast<std::size_t>(q.c)], k, hist_dt, q.h);
  q.touching = 1;
  q.f = cf.force_i;
  q.t = cf.torque_i;
}

template <int D>
void DemSolver<D>::gather(int i, const V& gravity, const ExternalLoad<D>& load) {
  V f = g_.mass[i] * gravity;
  W t = W::Zero();
  const V fe = load.force.empty() ? V(V::Zero()) : load.force[i];
  const W te = load.torque.empty() ? W(W::Zero()) : load.torque[i];
  f += fe;
  t += te;
  ext_f_last_[i] = fe;
  ext_t_last_[i] = te;
  for (int k = pair_start_[i]; k < pair_start_[i + 1]; ++k) {
    const Pair& p = pairs_[pair_list_[k]];
    if (p.i == i) {
      f += p.f;
      t += p.ti;
    } else {
      f -= p.f;
      t += p.tj;
    }
  }
  for (int k = wall_start_[i]; k < wall_start_[i + 1]; ++k) {
    f += wall_pairs_[k].f;
    t += wall_pairs_[k].t;
  }
  force_[i] = f;
  torque_[i] = t;
}

template <int D>
void DemSolver<D>::compute_forces(const V& gravity, const ExternalLoad<D>& load, double hist_dt) {
  with_normal_law(cp_.normal, [&](auto law) { compute_forces_with<decltype(law)>(gravity, load, hist_dt); });
}

template <int D>
template <class Normal>
void DemSolver<D>::compute_forces_with(const V& gravity, const ExternalLoad<D>& load, double hist_dt) {
  const long np = static_cast<long>(active_pairs_.size());
  const long nw = static_cast<long>(active_wall_pairs_.size());
  const long ng = static_cast<long>(active_grains_.size());
  // Each contact writes only its own record, each grain sums its own contacts in a
  // fixed order: no races, and the result does not depend on the thread count.
#pragma omp parallel if (np + ng > kParallelMin)
  {
#pragma omp for schedule(static)
    for (long k = 0; k < np; ++k) evaluate_pair_with<Normal>(pairs_[active_pairs_[k]], hist_dt);
#pragma omp for schedule(static)
    for (long k = 0; k < nw; ++k) evaluate_wall_pair_with<Normal>(wall_pairs_[active_wall_pairs_[k]], hist_dt);
#pragma omp for schedule(static)
    for (long k = 0; k < ng; ++k) gather(active_grains_[k], gravity, load);
  }
  pair_evals_ += static_cast<std::uint64_t>(np + nw);
  had_load_ = !load.force.empty() || !load.torque.empty();
}

// Explicit instantiations of the members defined here (the class is instantiated in dem_solver.cpp).
template void DemSolver<2>::evaluate_pair(Pair&, double);
template void DemSolver<2>::evaluate_wall_pair(WallPair&, double);
template void DemSolver<2>::gather(int, const V&, const ExternalLoad<2>&);
template void DemSolver<2>::compute_forces(const V&, const ExternalLoad<2>&, double);
template void DemSolver<3>::evaluate_pair(Pair&, double);
template void DemSolver<3>::evaluate_wall_pair(WallPair&, double);
template void DemSolver<3>::gather(int, const V&, const ExternalLoad<3>&);
template void DemSolver<3>::compute_forces(const V&, const ExternalLoad<3>&, double);

}  // namespace scour::sediment
