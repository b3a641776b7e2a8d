// The pressure systems the PPE and cg-ssor tests share: a jittered block of water particles
// (its top row free surface), its assembled system, and a solve checked on one and two threads.
#pragma once

#include "scour/fluid/kernel.hpp"
#include "scour/fluid/neighbour_grid.hpp"
#include "scour/fluid/ppe.hpp"
#include "scour/fluid/pressure_solver.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace scour::testing {

using fluid::PpeSystem;
using fluid::Vec;

struct Scene {
  std::vector<Vec<2>> x;
  std::vector<std::uint8_t> unknown, dirichlet;
  std::vector<double> density, pnd;
};

// A perturbed block of water whose top row is free surface (Dirichlet).
inline Scene block(int nx, int ny, double l0, unsigned seed, bool with_surface = true) {
  Scene s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.1 * l0, 0.1 * l0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      s.x.emplace_back(i * l0 + jitter(rng), j * l0 + jitter(rng));
      const bool top = with_surface && j == ny - 1;
      s.unknown.push_back(top ? 0 : 1);
      s.dirichlet.push_back(top ? 1 : 0);
      s.density.push_back(1000.0);
    }
  return s;
}

// The PPE input of these scenes: r_e = 3.1 l0 for the Laplacian, 2.1 l0 for the source, Δt = 1 ms.
inline fluid::PpeInput ppe_input(double l0) {
  const auto ref = fluid::lattice_reference<2>(2.1 * l0, l0);
  const auto lap = fluid::lattice_reference<2>(3.1 * l0, l0);
  fluid::PpeInput in;
  in.re = 3.1 * l0;
  in.n0_lap = lap.n0;
  in.lambda = lap.lambda;
  in.n0_source = ref.n0;
  in.dt = 1e-3;
  in.l0 = l0;
  return in;
}

inline PpeSystem assemble(Scene& s, double l0) {
  fluid::NeighbourGrid<2> g;
  Vec<2> lo(-1, -1), hi(1, 1);
  g.build(std::span<const Vec<2>>(s.x), 3.6 * l0, lo, hi);
  const fluid::PpeInput in = ppe_input(l0);
  s.pnd.assign(s.x.size(), 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.97, 1.03);
  for (auto& n : s.pnd) n = in.n0_source * u(rng);
  PpeSystem sys;
  fluid::assemble_ppe<2>(s.x, g.list(), s.unknown, s.dirichlet, s.density, s.pnd, {}, in, sys);
  return sys;
}

// Solves sys with a solver of the given type on one and on two OpenMP threads: converged both
// times, the same iterations and the same bits. Returns the one-thread result.
struct ThreadedSolve {
  fluid::SolveStats stats;
  Eigen::VectorXd x;
};
inline ThreadedSolve solve_on_one_and_two_threads(fluid::SolverType type, const PpeSystem& sys, double tol) {
  const int saved = omp_get_max_threads();
  ThreadedSolve first;
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    auto solver = fluid::make_pressure_solver({type, tol, 100000});
    Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
    const fluid::SolveStats st = solver->solve(sys.A, sys.b, x);
    EXPECT_TRUE(st.converged) << threads << " threads";
    if (threads == 1) {
      first = {st, x};
    } else {
      EXPECT_EQ(st.iterations, first.stats.iterations);
      EXPECT_EQ(x, first.x);
    }
  }
  omp_set_num_threads(saved);
  return first;
}

}  // namespace scour::testing
