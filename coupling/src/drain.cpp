// Pore-water drainage (docs/coupling.md §5): a settling grain and the water trapped below it
// exchange places (moved here from grain_phase.cpp unchanged).
#include "scour/coupling/grain_phase.hpp"

#include "scour/fluid/fluid_solver.hpp"
#include "scour/fluid/kernel.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace scour::coupling {

namespace {
using V2 = Eigen::Vector2d;
}  // namespace

// Pore-water drainage by exchange (docs/coupling.md §5). A water particle in the pores of a
// deposit (its PND at least 2/3 solid, with a grain among its neighbours: the fluid solver's
// pore-water test), lying against a non-moving solid and below the centre of a grain in
// contact with it, cannot flow out: a water particle is one lattice cell, larger than the
// pores between the grains around it, and it holds the grain up (the grain-water contact).
// In reality the settling grain displaces that water upwards through the pores. Here the
// two exchange places: the grain moves down into the water's place (pushed out of overlap
// with the solids there, or as far down as it fits where the pore is narrower than a
// grain), the water goes up into the grain's old place (or on to the contact distance above
// the grain's new place, where the grain went down less than that). Each keeps its own
// velocity, so momentum is unchanged exactly, and counts and volumes are unchanged; the
// potential energy the heavier grain releases is dissipated, as the pore flow would dissipate
// it. A grain that would land closer than the contact distance to other water, or leave the
// water closer than that to any particle, is not moved.
void GrainPhase::drain(fluid::Particles<2>& p, const fluid::NeighbourList& list, GrainReport& rep) {
  auto& g = dem_.grains();
  const double re = fc_.re_pnd * l0_, re2 = re * re, floor = fluid::kMinDistanceRatio * l0_;
  const double d = l0_, d2 = d * d;
  swapped_.assign(p.size(), 0);
  auto trapped = [&](std::size_t j) {
    double all = 0, solid = 0;
    bool grain = false;
    for (int q : list.of(j)) {
      const auto qq = static_cast<std::size_t>(q);
      const double r2 = (p.position[qq] - p.position[j]).squaredNorm();
      if (qq == j || r2 >= re2) continue;
      const double w = fluid::weight(std::max(std::sqrt(r2), floor), re);
      all += w;
      if (p.kind[qq] == fluid::Kind::Water) continue;
      solid += w;
      if (p.flags[qq] & fluid::flag::driven) grain = true;
    }
    return grain && solid >= fluid::FluidSolver<2>::kPoreSolidFraction * all;
  };
  bool any = false;
  for (std::size_t k = 0; k < g.size(); ++k) {
    if (g.fixed[k]) continue;
    const auto i = static_cast<std::size_t>(index_of_id_[static_cast<std::size_t>(g.id[k])]);
    if (swapped_[i]) continue;
    const V2 xi = p.position[i];
    // candidates: trapped water below the grain's centre, in contact, the most directly below first
    cand_.clear();
    for (int j : list.of(i)) {
      const auto jj = static_cast<std::size_t>(j);
      if (p.kind[jj] != fluid::Kind::Water || swapped_[jj]) continue;
      const V2 r = xi - p.position[jj];
      const double r2 = r.squaredNorm();
      if (r2 >= d2 || r2 == 0.0 || r.y() <= 0.0 || !trapped(jj)) continue;
      // trapped against the bed: a non-moving solid (wall, bed, resettled grain) under or beside it
      bool carried = false;
      for (int q : list.of(jj)) {
        const auto qq = static_cast<std::size_t>(q);
        if (fluid::moves(p.kind[qq])) continue;
        const V2 nb = p.position[jj] - p.position[qq];
        if (nb.squaredNorm() < d2 && nb.y() >= -0.05 * nb.norm()) carried = true;
      }
      if (carried) cand_.push_back({r.y() / std::sqrt(r2), j});
    }
    std::sort(cand_.begin(), cand_.end(), [](const auto& u, const auto& v) { return u.first > v.first; });
    V2 x = xi, xw = xi;  // the grain's and the water's new places
    bool fits = false;
    std::size_t w = 0;
    for (const auto& cw : cand_) {
      w = static_cast<std::size_t>(cw.second);
      // the grain as low as it fits on the way from its place to the water's: at the water's
      // place, pushed out of overlap with the solids around it, or, where the pore is narrower
      // than a grain, higher up towards its old place
      const double tight2 = (1 - gp_.max_overlap) * (1 - gp_.max_overlap) * d2;  // the contact's design overlap
      auto fits_at = [&](const V2& at) {
        for (int q : list.of(i)) {
          const auto qq = static_cast<std::size_t>(q);
          if (qq == i || qq == w || p.kind[qq] == fluid::Kind::Water) continue;
          if ((at - p.position[qq]).squaredNorm() < tight2) return false;
        }
        return true;
      };
      fits = false;
      for (int t = 0; t < 10 && !fits; ++t) {
        x = p.position[w] + (0.1 * t) * (xi - p.position[w]);
        for (int it = 0; it < 20; ++it)
          for (int q : list.of(i)) {
            const auto qq = static_cast<std::size_t>(q);
            if (qq == i || qq == w || p.kind[qq] == fluid::Kind::Water) continue;
            const V2 r = x - p.position[qq];
            const double r2 = r.squaredNorm();
            if (r2 < d2 && r2 > 0.0) x += (d / std::sqrt(r2) - 1.0) * r;
          }
        fits = fits_at(x);
      }
      if (x.y() > xi.y() - 0.05 * l0_) fits = false;  // the grain must go down
      // no other water particle within the grain-water contact distance of the new place: the
      // grain must not land on water it would squeeze (the contact spring would launch both)
      const double dc2 = kWaterContact * kWaterContact * d2;
      for (int q : list.of(i)) {
        const auto qq = static_cast<std::size_t>(q);
        if (!fits) break;
        if (qq == w || p.kind[qq] != fluid::Kind::Water) continue;
        if ((x - p.position[qq]).squaredNorm() < dc2) fits = false;
      }
      // The water goes up to the grain's old place, or, where the grain went down less than
      // the contact distance, further along the same line to the contact distance above the
      // grain's new place, and only where no other particle is closer than that: a water
      // particle put right on top of the grain (0.3 l0 from it, seen) made the next pressure
      // solve throw it out at 30 m/s and the run blow up.
      if (fits) {
        const V2 up = xi - x;
        const double r = up.norm();
        fits = r > 1e-3 * d;
        if (fits) xw = x + std::max(r, kWaterContact * d) * (up / r);
        for (int q : list.of(i)) {
          const auto qq = static_cast<std::size_t>(q);
          if (!fits) break;
          if (qq != i && qq != w && (xw - p.position[qq]).squaredNorm() < dc2) fits = false;
        }
      }
      if (fits) break;
    }
    if (!fits) continue;
    p.position[w] = xw;
    p.position[i] = x;
    g.position[k] = x;
    swapped_[i] = swapped_[w] = 1;
    any = true;
    ++rep.drained;
  }
  if (any) dem_.force_rebuild();
}

}  // namespace scour::coupling
