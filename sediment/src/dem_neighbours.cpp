// DemSolver: the Verlet neighbour list (cell grid + skin) and the contact histories it carries.
#include "scour/sediment/dem_solver.hpp"

#include "dem_internal.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace scour::sediment {

// ---- neighbour list -------------------------------------------------------------

template <int D>
const ContactHistory<D>* DemSolver<D>::carried(std::int64_t a, std::int64_t b) const {
  const Carried key{a, b, {}};
  auto it = std::lower_bound(carry_.begin(), carry_.end(), key);
  if (it != carry_.end() && it->a == a && it->b == b) return &it->h;
  return nullptr;
}

// Keeps the history of touching contacts, keyed by grain ids, oriented from the grain
// with the smaller id.
template <int D>
void DemSolver<D>::histories(std::vector<Carried>& out) const {
  out.clear();
  for (const Pair& p : pairs_) {
    if (!p.touching) continue;
    const std::int64_t a = g_.id[p.i], b = g_.id[p.j];
    ContactHistory<D> h = p.h;
    if (a > b) {
      h.slip = -h.slip;
      h.roll = -h.roll;
    }
    out.push_back({std::min(a, b), std::max(a, b), h});
  }
  for (const WallPair& q : wall_pairs_) {
    if (q.touching) out.push_back({g_.id[q.i], -1 - static_cast<std::int64_t>(q.w), q.h});
  }
  std::sort(out.begin(), out.end());
}

template <int D>
void DemSolver<D>::collect_history() {
  histories(carry_);
}

template <int D>
int DemSolver<D>::intern_constants(double mass, double radius, double roll_inertia) {
  const ConstKey key{std::bit_cast<std::uint64_t>(mass), std::bit_cast<std::uint64_t>(radius),
                     std::bit_cast<std::uint64_t>(roll_inertia)};
  const auto [it, added] = const_index_.try_emplace(key, static_cast<int>(consts_.size()));
  if (added) consts_.push_back(pair_constants(cp_, mass, radius, roll_inertia));
  return it->second;
}

template <int D>
void DemSolver<D>::rebuild() {
  const std::size_t n = g_.size();
  // 1. the histories of touching contacts (already collected by remove_grains)
  if (!carry_ready_) collect_history();
  carry_ready_ = false;

  // 2. candidate pairs within R_i + R_j + skin
  const double dmax = g_.max_diameter();
  skin_ = np_.skin * dmax;
  pairs_.clear();
  consts_.clear();
  const_index_.clear();
  if (n > 1) {
    grid_.build(std::span<const V>(g_.position), dmax + skin_);
    grid_.for_each_pair(std::span<const V>(g_.position), dmax + skin_,
                        [&](std::size_t a, std::size_t b) {
                          if (g_.fixed[a] && g_.fixed[b]) return;
                          const double reach =
                              0.5 * (g_.diameter[a] + g_.diameter[b]) + skin_;
                          if ((g_.position[a] - g_.position[b]).squaredNorm() >= reach * reach)
                            return;
                          // i is the smaller index, so the orientation does not depend
                          // on the cell visiting order
                          const int i = static_cast<int>(std::min(a, b));
                          const int j = static_cast<int>(std::max(a, b));
                          Pair p;
                          p.i = i;
                          p.j = j;
                          const double ri = 0.5 * g_.diameter[i], rj = 0.5 * g_.diameter[j];
                          const double mi = g_.mass[i], mj = g_.mass[j];
                          const double m_eff =
                              g_.fixed[j] ? mi : (g_.fixed[i] ? mj : reduced(mi, mj));
                          const double ii = g_.inertia[i] + mi * ri * ri;
                          const double ij = g_.inertia[j] + mj * rj * rj;
                          const double i_roll =
                              g_.fixed[j] ? ii : (g_.fixed[i] ? ij : reduced(ii, ij));
                          p.c = intern_constants(m_eff, reduced(ri, rj), i_roll);
                          const std::int64_t ia = g_.id[i], ib = g_.id[j];
                          if (const auto* h = carried(std::min(ia, ib), std::max(ia, ib))) {
                            p.h = *h;
                            p.touching = 1;  // it was touching when last evaluated
                            if (ia > ib) {
                              p.h.slip = -p.h.slip;
                              p.h.roll = -p.h.roll;
                            }
                          }
                          pairs_.push_back(p);
                        });
  }
  // pairs in a canonical order (by i, then j) so the lists do not depend on the grid
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) {
    return a.i < b.i || (a.i == b.i && a.j < b.j);
  });

  // 3. per-grain CSR of pair indices
  counts_.assign(n + 1, 0);
  for (const Pair& p : pairs_) {
    ++counts_[p.i + 1];
    ++counts_[p.j + 1];
  }
  pair_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) pair_start_[i + 1] = pair_start_[i] + counts_[i + 1];
  pair_list_.resize(pair_start_[n]);
  counts_.assign(pair_start_.begin(), pair_start_.end() - 1);
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    pair_list_[counts_[pairs_[k].i]++] = static_cast<int>(k);
    pair_list_[counts_[pairs_[k].j]++] = static_cast<int>(k);
  }

  // 4. grain–wall candidates, grouped by grain
  wall_pairs_.clear();
  wall_start_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    wall_start_[i] = static_cast<int>(wall_pairs_.size());
    if (g_.fixed[i]) continue;
    const double r = 0.5 * g_.diameter[i];
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      if (!walls_[w].active) continue;
      V nrm;
      if (walls_[w].distance(g_.position[i], nrm) >= r + skin_) continue;
      WallPair q;
      q.i = static_cast<int>(i);
      q.w = static_cast<int>(w);
      q.c = intern_constants(g_.mass[i], r, g_.inertia[i] + g_.mass[i] * r * r);
      if (const auto* h = carried(g_.id[i], -1 - static_cast<std::int64_t>(w))) {
        q.h = *h;
        q.touching = 1;
      }
      wall_pairs_.push_back(q);
    }
  }
  wall_start_[n] = static_cast<int>(wall_pairs_.size());

  for (std::size_t i = 0; i < n; ++i) x_ref_[i] = g_.position[i];
  ++rebuilds_;
  need_rebuild_ = false;
  // force_/torque_ stay valid: the contacts are the same, only their records moved
  rebuild_active_full();
}

template <int D>
void DemSolver<D>::rebuild_active_full() {
  active_grains_.clear();
  for (std::size_t i = 0; i < g_.size(); ++i) {
    if (awake(static_cast<int>(i))) active_grains_.push_back(static_cast<int>(i));
  }
  active_pairs_.clear();
  mixed_pairs_.clear();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const bool ai = awake(pairs_[k].i), aj = awake(pairs_[k].j);
    if (ai || aj) active_pairs_.push_back(static_cast<int>(k));
    if ((ai && g_.sleeping[pairs_[k].j]) || (aj && g_.sleeping[pairs_[k].i])) {
      mixed_pairs_.push_back(static_cast<int>(k));
    }
  }
  active_wall_pairs_.clear();
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
    if (awake(wall_pairs_[k].i)) active_wall_pairs_.push_back(static_cast<int>(k));
  }
}

template <int D>
void DemSolver<D>::rebuild_active_filtered() {
  std::erase_if(active_grains_, [&](int i) { return !awake(i); });
  std::erase_if(active_pairs_,
                [&](int k) { return !awake(pairs_[k].i) && !awake(pairs_[k].j); });
  mixed_pairs_.clear();
  for (int k : active_pairs_) {
    const Pair& p = pairs_[k];
    if ((awake(p.i) && g_.sleeping[p.j]) || (awake(p.j) && g_.sleeping[p.i])) {
      mixed_pairs_.push_back(k);
    }
  }
  std::erase_if(active_wall_pairs_, [&](int k) { return !awake(wall_pairs_[k].i); });
}

// Explicit instantiations of the members defined here (the class is instantiated in dem_solver.cpp).
template const ContactHistory<2>* DemSolver<2>::carried(std::int64_t, std::int64_t) const;
template void DemSolver<2>::histories(std::vector<Carried>&) const;
template void DemSolver<2>::collect_history();
template int DemSolver<2>::intern_constants(double, double, double);
template void DemSolver<2>::rebuild();
template void DemSolver<2>::rebuild_active_full();
template void DemSolver<2>::rebuild_active_filtered();
template const ContactHistory<3>* DemSolver<3>::carried(std::int64_t, std::int64_t) const;
template void DemSolver<3>::histories(std::vector<Carried>&) const;
template void DemSolver<3>::collect_history();
template int DemSolver<3>::intern_constants(double, double, double);
template void DemSolver<3>::rebuild();
template void DemSolver<3>::rebuild_active_full();
template void DemSolver<3>::rebuild_active_filtered();

}  // namespace scour::sediment
