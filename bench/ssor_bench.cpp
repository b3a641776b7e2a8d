// cg-ssor kernel timing (docs/performance.md, "cg-ssor on packed rows"): the best of N cold
// solves of the ppe_bench block (side x side particles, r_e = 3.1 l0, top row free surface),
// with the AVX2 + FMA kernels and with the baseline build of the same kernels, on 1 and on all
// threads; and the best solve capped at max_iterations = 1 (the set-up, one iteration and the
// next one's two sweeps, about set-up + 2 iterations). Prints a hash of the solution's bits:
// the two kernel builds must print the same one.
//
//   build/bench/ssor_bench [side=60] [repeats=300]
#include "scour/fluid/pressure_solver.hpp"

#include "ppe_block.hpp"

#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

using namespace scour::fluid;
using scour::bench::make_system;
using scour::bench::now;

namespace {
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
