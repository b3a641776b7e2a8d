// Resettlement (docs/coupling.md §5): grains at rest on the bed, whose contacts can carry
// them, rejoin it as bed particles (moved here from grain_phase.cpp unchanged).
#include "scour/coupling/grain_phase.hpp"

#include "scour/fluid/particles.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

namespace scour::coupling {

namespace {
using V2 = Eigen::Vector2d;

// Whether contact forces at the supports can carry the grain's weight (2D Coulomb statics):
// each contact force lies within the friction angle φ = atan μ of its normal n (support ->
// grain, unit), so the forces span the cone of the normals rotated by ±φ; the weight is
// carried when the upward direction lies in that cone. One support within φ of straight
// below, or two with up between them: up = a α + b β with α, β >= 0 for a.x > 0 > b.x iff
// a × b > 0. This includes a grain wedged between a bed grain below and a wall or grain
// above its centre on the other side. Rolling resistance is left out (on the safe side).
bool carries_weight(const std::vector<V2>& normals, double mu) {
  const double c = 1.0 / std::sqrt(1.0 + mu * mu), s = mu * c;  // cos φ, sin φ
  for (const V2& n : normals)
    if (n.y() >= c) return true;  // within φ of straight below
  auto rotated = [&](const V2& n, double sg) { return V2(c * n.x() - sg * s * n.y(), sg * s * n.x() + c * n.y()); };
  for (const V2& n : normals)
    for (double sa : {-1.0, 1.0}) {
      const V2 a = rotated(n, sa);
      if (a.x() <= 0) continue;
      for (const V2& m : normals)
        for (double sb : {-1.0, 1.0}) {
          const V2 b = rotated(m, sb);
          if (b.x() < 0 && a.x() * b.y() - a.y() * b.x() > 0) return true;
        }
    }
  return false;
}
}  // namespace

bool GrainPhase::left_pocket(std::size_t k) const {
  return pick_far_[k] >= gp_.rejoin_distance * l0_ || (gp_.rejoin_time > 0 && pick_time_[k] >= gp_.rejoin_time);
}

void GrainPhase::resettle(fluid::Particles<2>& p, const fluid::NeighbourList& list, double dt,
                          ErosionModel* erosion, GrainReport& rep) {
  auto& g = dem_.grains();
  const double vs = gp_.resettle_speed;
  const double drift = vs * gp_.resettle_time;
  // At rest: over the last resettle_time the grain stayed within resettle_speed x
  // resettle_time of where it was, i.e. its mean speed was below resettle_speed. Its
  // instantaneous speed is not the test: the water's velocity noise (0.07 m/s rms in still
  // water, docs/coupling.md §5) keeps a grain in a deposit jostling in place at a few cm/s.
  for (std::size_t k = 0; k < g.size(); ++k) {
    if (g.fixed[k]) continue;
    pick_far_[k] = std::max(pick_far_[k], (g.position[k] - pick_[k]).norm());
    pick_time_[k] += dt;
    if (slow_[k] < 0 || (g.position[k] - anchor_[k]).norm() > drift) {
      anchor_[k] = g.position[k];
      slow_[k] = 0.0;
    } else {
      slow_[k] += dt;
    }
  }
  if (!gp_.resettle || !erosion) return;
  auto at_rest = [&](std::size_t k) { return !g.fixed[k] && slow_[k] >= gp_.resettle_time; };
  for (std::size_t k = 0; k < g.size(); ++k) {
    // A grain rejoins only once it has left its pocket (rejoin_distance, rejoin_time); the
    // resting grains of its cluster rejoin with it whether or not they have.
    if (!at_rest(k) || !left_pocket(k)) continue;
    // Supported: touching the bed, with supports whose normals (support -> grain) enclose the
    // upward direction, so that their contact forces can carry the grain. A support is a
    // fixed particle or a moving grain at rest itself: an arch of resting grains over a pore
    // carries its members, none of which alone finds only fixed supports. A grain does not
    // rest on water: water trapped under it drains by exchange (drain).
    touching_.clear();
    dem_.touching(k, touching_);
    bool on_bed = false;
    normals_.clear();
    for (int j : touching_) {
      const auto jj = static_cast<std::size_t>(j);
      if (!g.fixed[jj] && !at_rest(jj)) continue;
      const int pj = index_of_id_[static_cast<std::size_t>(g.id[jj])];
      if (g.fixed[jj] && pj >= 0 && (p.flags[static_cast<std::size_t>(pj)] & fluid::flag::movable_bed)) on_bed = true;
      normals_.push_back((g.position[k] - g.position[jj]).normalized());
    }
    if (!on_bed || !carries_weight(normals_, gp_.contact.friction)) continue;
    // The grain rejoins the bed, and with it every resting grain of its resting cluster (the
    // resting grains touching it, and theirs): a grain that carried it must not move away
    // from under it once it is bed.
    cluster_.assign(1, static_cast<int>(k));
    for (std::size_t c = 0; c < cluster_.size(); ++c) {
      const auto m = static_cast<std::size_t>(cluster_[c]);
      const auto i = static_cast<std::size_t>(index_of_id_[static_cast<std::size_t>(g.id[m])]);
      // At its own position, less the overlap with the non-moving particles it rests on: that
      // overlap is the softened contact's (contact.max_overlap), and the bed is rigid — bed
      // particles sit one spacing apart, so must a grain that becomes one.
      V2 x = g.position[m];
      for (int it = 0; it < 20; ++it)
        for (int q : list.of(i)) {
          const auto qq = static_cast<std::size_t>(q);
          if (qq == i || fluid::moves(p.kind[qq])) continue;
          const V2 r = x - p.position[qq];
          const double r2 = r.squaredNorm();
          if (r2 < l0_ * l0_ && r2 > 0.0) x += (l0_ / std::sqrt(r2) - 1.0) * r;
        }
      g.position[m] = x;
      rejoined_.push_back({g.id[m], pick_[m], x, pick_time_[m]});
      p.kind[i] = fluid::Kind::WallSurface;  // surface kind 0
      p.flags[i] = static_cast<std::uint8_t>((p.flags[i] | fluid::flag::movable_bed) & ~fluid::flag::driven);
      p.position[i] = x;
      p.velocity[i].setZero();
      p.pressure[i] = 0.0;
      dem_.set_fixed(m, true);
      slow_[m] = -1.0;
      ++rep.resettled;
      touching_.clear();
      dem_.touching(m, touching_);
      for (int j : touching_)
        if (at_rest(static_cast<std::size_t>(j)) && std::find(cluster_.begin(), cluster_.end(), j) == cluster_.end())
          cluster_.push_back(j);
    }
    for (int m : cluster_) {
      const auto i = static_cast<std::size_t>(index_of_id_[static_cast<std::size_t>(g.id[static_cast<std::size_t>(m)])]);
      rep.covered += erosion->resettle(p, i, list, fc_.re_pnd, n0_pnd_, gp_.cover_ratio);
    }
  }
}

}  // namespace scour::coupling
