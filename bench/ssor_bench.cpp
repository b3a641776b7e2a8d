// cg-ssor kernel timing (docs/performance.md, "cg-ssor on packed rows"): the best of N cold
// solves of the ppe_bench block (side x side particles, r_e = 3.1 l0, top row free surface),
// with the AVX2 + FMA kernels and with the baseline build of the same kernels, on 1 and on all
// threads; and the best solve capped at max_iterations = 1 (the set-up, one iteration and the
// next one's two sweeps, about set-up + 2 iterations). Prints a hash of the solution's bits:
// the two kernel builds must print the same one.
//
//   build/bench/ssor_bench [side=60] [repeats=300]
#include "scour/fluid/kernel.hpp"
#include "scour/fluid/neighbour_grid.hpp"
#include "scour/fluid/ppe.hpp"
#include "scour/fluid/pressure_solver.hpp"

#include <omp.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>

using namespace scour::fluid;

namespace {
double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

PpeSystem make_system(int side, double l0) {
  std::vector<Vec<2>> x;
  std::vector<std::uint8_t> unknown, dirichlet;
  std::vector<double> density, pnd;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jit(-0.1 * l0, 0.1 * l0), u(0.98, 1.02);
  const auto ref = lattice_reference<2>(2.1 * l0, l0), lap = lattice_reference<2>(3.1 * l0, l0);
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      x.emplace_back(i * l0 + jit(rng), j * l0 + jit(rng));
      const bool top = j == side - 1;
      unknown.push_back(!top);
      dirichlet.push_back(top);
      density.push_back(1000.0);
      pnd.push_back(ref.n0 * u(rng));
    }
  NeighbourGrid<2> g;
  g.build(std::span<const Vec<2>>(x), 3.6 * l0, Vec<2>(-l0, -l0), Vec<2>(side * l0, side * l0));
  PpeInput in;
  in.re = 3.1 * l0;
  in.n0_lap = lap.n0;
  in.lambda = lap.lambda;
  in.n0_source = ref.n0;
  in.dt = 1e-3;
  in.l0 = l0;
  in.relaxation = 0.2;
  in.compressibility = 0.45e-9;
  PpeSystem sys;
  assemble_ppe<2>(x, g.list(), unknown, dirichlet, density, pnd, {}, in, sys);
  return sys;
}

std::uint64_t bits_hash(const Eigen::VectorXd& x) {
  std::uint64_t h = 1469598103934665603ull;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    std::uint64_t b;
    std::memcpy(&b, &x[i], sizeof b);
    h = (h ^ b) * 1099511628211ull;
  }
  return h;
}
}  // namespace

int main(int argc, char** argv) {
  const int side = argc > 1 ? std::atoi(argv[1]) : 60;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 300;
  if (side < 4 || repeats < 1) {
    std::fprintf(stderr, "usage: ssor_bench [side >= 4] [repeats >= 1]\n");
    return 2;
  }
  const PpeSystem sys = make_system(side, 0.01);
  std::printf("unknowns,nnz,kernels,threads,iterations,best_solve_ms,best_capped_ms,us_per_iteration_after_capped,bits\n");
  const int max_threads = omp_get_max_threads();
  for (const bool vector : {true, false}) {
    if (vector && !ssor_vector_kernels_available()) continue;
    for (const int threads : {1, max_threads}) {
      omp_set_num_threads(threads);
      SolverParams p{SolverType::CgSsor, 1e-8, 20000};
      p.vector_kernels = vector;
      auto full = make_pressure_solver(p);
      p.max_iterations = 1;
      auto one = make_pressure_solver(p);
      double best = 1e30, best_one = 1e30;
      int iterations = 0;
      std::uint64_t h = 0;
      for (int r = 0; r < repeats; ++r) {
        Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
        double t0 = now();
        iterations = full->solve(sys.A, sys.b, x).iterations;
        best = std::min(best, now() - t0);
        if (r == 0) h = bits_hash(x);
        Eigen::VectorXd y = Eigen::VectorXd::Zero(sys.A.rows());
        t0 = now();
        one->solve(sys.A, sys.b, y);
        best_one = std::min(best_one, now() - t0);
      }
      std::printf("%ld,%ld,%s,%d,%d,%.3f,%.3f,%.2f,%016llx\n", long(sys.A.rows()), long(sys.A.nonZeros()),
                  vector ? "avx2" : "baseline", threads, iterations, 1e3 * best, 1e3 * best_one,
                  1e6 * (best - best_one) / (iterations - 1), static_cast<unsigned long long>(h));
      std::fflush(stdout);
    }
  }
}
