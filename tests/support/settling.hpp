// Shared by the dem-mode validation tests (docs/coupling.md): the drag law's terminal velocity
// of one grain, evaluated independently of the code, and a simulation config from a case.
#pragma once

#include "scour/coupling/simulation.hpp"
#include "scour/scene/case.hpp"

#include <cmath>

namespace scour::testing {

// Terminal velocity from (ρ_s − ρ) g V = ½ ρ C_d(Re) A w² with the Dallavalle C_d, by
// bisection (an independent evaluation of the law, shared/data/settling.md).
inline double dallavalle_terminal_velocity(double d, double rho_s, double rho, double nu, double g) {
  const double s = rho_s / rho;
  auto residual = [&](double w) {
    const double cd = std::pow(0.63 + 4.8 / std::sqrt(w * d / nu), 2);
    return 4.0 * (s - 1.0) * g * d / (3.0 * cd) - w * w;
  };
  double lo = 1e-6, hi = 10.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// The simulation config of a case without open boundaries (the tests' still tanks).
inline coupling::SimulationConfig tank_config(const scene::Case& c) {
  coupling::SimulationConfig cfg;
  cfg.fluid = c.fluid;
  cfg.probes = c.probes;
  cfg.erosion = c.erosion;
  cfg.erosion_enabled = c.erosion_enabled;
  cfg.sediment_mode = c.sediment_mode;
  cfg.grains = c.grains;
  for (const auto& q : c.reference_bed) cfg.reference_bed.emplace_back(q[0], q[1]);
  return cfg;
}

}  // namespace scour::testing
