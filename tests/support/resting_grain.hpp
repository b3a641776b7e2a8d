// A grain (or none) resting on the floor of the still settling tank, 0.15 m deep, measured
// over [0.2, 1.2] s (docs/coupling.md §3, "A grain at rest on the floor"): shared by the CI
// test of the grain forces and its long, many-member version.
#pragma once

#include "run_scour.hpp"
#include "settling.hpp"

#include "scour/coupling/simulation.hpp"
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <cmath>
#include <numbers>
#include <string>

namespace scour::testing {

struct Resting {
  double rms = 0;      // time mean of the water's rms speed (m/s)
  double floor = 0;    // time mean of the floor's pressure load Σ p l0² over its surface particles (N)
  double window = 0;   // mean pressure on the floor particles within ±1.5 l0 of x = 0.095 m less that 5-9 l0 beside it (Pa)
  double support = 0;  // time mean of the grain's contact reaction on the floor at rest, m_s g − F_p,z (N)
  double at = 0;       // time mean pressure of the particle nearest the grain's centre (0.095, 0.005) m: the grain, or water (Pa)
};

inline constexpr double kRestingGrainDensity = 2650.0;  // kg/m³, the settling case's grain
inline constexpr double kRestingGrainD = 0.01;          // m, its diameter = l0
// The grain's volume (a sphere) and submerged weight (N) in water of 1000 kg/m³.
inline double resting_grain_volume() { return std::numbers::pi * std::pow(kRestingGrainD, 3) / 6.0; }
inline double resting_grain_submerged_weight() {
  return (kRestingGrainDensity - 1000.0) * resting_grain_volume() * 9.81;
}

// The member `seed` of a seeded ensemble (case.seed = seed, particles.jitter = 0.01, as scour
// ensemble makes them), with the grain at (0.095, 0.005) m on the floor particle below it
// (or, grain = false, the same tank without it), fluid preset `scheme`.
inline Resting rest(bool grain, const std::string& reaction, int seed, const std::string& scheme = "paper") {
  const double t0 = 0.2, t1 = 1.2;
  auto c = scene::load_case(case_file("settling_grain.toml"), {{"time.end", std::to_string(t1)},
                                                               {"sediment.pressure_reaction", "\"" + reaction + "\""},
                                                               {"case.seed", std::to_string(seed)},
                                                               {"particles.jitter", "0.01"},
                                                               {"fluid.scheme", "\"" + scheme + "\""}});
  c.water[0].hi[1] = 0.15;
  c.sediment_boxes[0].lo = {0.09, 0.0};
  c.sediment_boxes[0].hi = {0.10, 0.01};
  if (!grain) c.sediment_boxes.clear();
  coupling::Simulation<2> sim(tank_config(c), scene::build_particles<2>(c));
  Resting r;
  double tw = 0;
  const double l0 = 0.01;
  const Eigen::Vector2d centre(0.095, 0.005);
  const double m_s = kRestingGrainDensity * resting_grain_volume();
  while (sim.time() < t1 - 1e-12) {
    const double before = sim.time();
    sim.step(t1);
    const double dt = sim.time() - before;
    if (sim.time() < t0) continue;
    const auto& p = sim.particles();
    double u2 = 0, fl = 0, win = 0, far = 0, nearest = 1e9, p_at = 0;
    int nw = 0, nwin = 0, nfar = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.kind[i] == fluid::Kind::Water) u2 += p.velocity[i].squaredNorm(), ++nw;
      if (p.kind[i] == fluid::Kind::Water || p.kind[i] == fluid::Kind::Sediment) {
        const double d = (p.position[i] - centre).norm();
        if (d < nearest) nearest = d, p_at = p.pressure[i];
      }
      if (p.kind[i] == fluid::Kind::WallSurface && p.position[i].y() < 0 && p.position[i].y() > -l0 &&
          p.position[i].x() > 0 && p.position[i].x() < 0.2) {
        fl += p.pressure[i] * l0 * l0;
        if (std::abs(p.position[i].x() - 0.095) < 1.5 * l0) win += p.pressure[i], ++nwin;
        if (std::abs(p.position[i].x() - 0.095) > 5 * l0 && std::abs(p.position[i].x() - 0.095) < 9 * l0) far += p.pressure[i], ++nfar;
      }
    }
    r.rms += dt * std::sqrt(u2 / nw);
    r.floor += dt * fl;
    r.window += dt * (win / nwin - far / nfar);
    r.at += dt * p_at;
    if (grain) {
      const auto& g = sim.grains()->dem().grains();
      for (std::size_t k = 0; k < g.size(); ++k)
        if (!g.fixed[k]) r.support += dt * (m_s * 9.81 - sim.grains()->pressure_force(k).y());
    }
    tw += dt;
  }
  r.rms /= tw, r.floor /= tw, r.window /= tw, r.support /= tw, r.at /= tw;
  return r;
}

}  // namespace scour::testing
