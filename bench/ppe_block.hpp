#pragma once
// The pressure system the solver benchmarks share (ppe_bench, ssor_bench): a square block of
// side x side water particles jittered by ±0.1 l0, its top row free surface, r_e = 3.1 l0,
// the source from a PND perturbation of ±2 %.
#include "scour/fluid/kernel.hpp"
#include "scour/fluid/neighbour_grid.hpp"
#include "scour/fluid/ppe.hpp"

#include <chrono>
#include <random>
#include <vector>

namespace scour::bench {

inline double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

inline scour::fluid::PpeSystem make_system(int side, double l0) {
  std::vector<fluid::Vec<2>> x;
  std::vector<std::uint8_t> unknown, dirichlet;
  std::vector<double> density, pnd;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jit(-0.1 * l0, 0.1 * l0), u(0.98, 1.02);
  const auto ref = fluid::lattice_reference<2>(2.1 * l0, l0), lap = fluid::lattice_reference<2>(3.1 * l0, l0);
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      x.emplace_back(i * l0 + jit(rng), j * l0 + jit(rng));
      const bool top = j == side - 1;
      unknown.push_back(!top);
      dirichlet.push_back(top);
      density.push_back(1000.0);
      pnd.push_back(ref.n0 * u(rng));
    }
  fluid::NeighbourGrid<2> g;
  g.build(std::span<const fluid::Vec<2>>(x), 3.6 * l0, fluid::Vec<2>(-l0, -l0), fluid::Vec<2>(side * l0, side * l0));
  fluid::PpeInput in;
  in.re = 3.1 * l0;
  in.n0_lap = lap.n0;
  in.lambda = lap.lambda;
  in.n0_source = ref.n0;
  in.dt = 1e-3;
  in.l0 = l0;
  in.relaxation = 0.2;
  in.compressibility = 0.45e-9;
  fluid::PpeSystem sys;
  fluid::assemble_ppe<2>(x, g.list(), unknown, dirichlet, density, pnd, {}, in, sys);
  return sys;
}

}  // namespace scour::bench
