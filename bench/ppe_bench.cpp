// PPE solver comparison: CG-Jacobi, CG-SSOR, CG-IC, CG-AMG and CHOLMOD on MPS pressure systems of
// growing size, cold and warm-started, at 1 and all threads. Writes CSV to stdout.
//
//   build/bench/ppe_bench > docs/figures/ppe_bench.csv
//
// The system is the one the solver sees: a square block of water particles (jittered by
// ±0.1 l0) with its top row as free surface, r_e = 3.1 l0, source from a PND perturbation.
#include "scour/fluid/pressure_solver.hpp"

#include "ppe_block.hpp"

#include <omp.h>

#include <cstdio>
#include <string>

using namespace scour::fluid;

using scour::bench::make_system;
using scour::bench::now;

int main() {
  std::printf("unknowns,nnz,solver,threads,start,setup_and_solve_ms,iterations,residual\n");
  const int max_threads = omp_get_max_threads();
  for (int side : {60, 110, 200, 400}) {
    PpeSystem sys = make_system(side, 0.01);
    const SolverType types[] = {SolverType::CgJacobi, SolverType::CgIncompleteCholesky, SolverType::Cholmod,
                                SolverType::CgAmg, SolverType::CgSsor};
    for (int s = 0; s < 5; ++s) {
      if (types[s] == SolverType::Cholmod && side > 200) continue;
      for (int threads : {1, max_threads}) {
        omp_set_num_threads(threads);
        auto solver = make_pressure_solver({types[s], 1e-8, 20000});
        Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
        double t0 = now();
        SolveStats st = solver->solve(sys.A, sys.b, x);
        const double cold = 1e3 * (now() - t0);
        std::printf("%ld,%ld,%s,%d,cold,%.3f,%d,%.2e\n", long(sys.A.rows()), long(sys.A.nonZeros()), std::string(solver->name()).c_str(), threads,
                    cold, st.iterations, st.residual);
        // Warm start: the previous step's pressure is close; emulate with a 1 % perturbation.
        Eigen::VectorXd b2 = sys.b * 1.01;
        t0 = now();
        st = solver->solve(sys.A, b2, x);
        const double warm = 1e3 * (now() - t0);
        std::printf("%ld,%ld,%s,%d,warm,%.3f,%d,%.2e\n", long(sys.A.rows()), long(sys.A.nonZeros()), std::string(solver->name()).c_str(), threads,
                    warm, st.iterations, st.residual);
        std::fflush(stdout);
      }
    }
  }
}
