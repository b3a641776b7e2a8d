// The order the particle store is sorted into (FluidSolver::store_order, fluid.store_order):
// slices across the longest side put the PPE rows in the order of a line sweeping the flow,
// and cg-ssor, whose preconditioner depends on the row order, converges in fewer iterations
// there than in the neighbour-grid cell order (arbitrary inside a cell). The solution meets
// the same tolerance in either order.
#include "scour/fluid/fluid_solver.hpp"
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

using namespace scour::fluid;

namespace {

// The dam break of cases/dam_break.toml at l0 = 10 mm.
const char* kCase = R"(
[time]
end = 1.0
[particles]
spacing = 0.01
[[tank]]
min = [0.0, 0.0]
max = [1.0, 0.6]
[[water]]
min = [0.0, 0.0]
max = [0.2, 0.4]
[solver]
type = "cg-ssor"
)";

struct RunStats {
  long iterations = 0;
  int steps = 0;
  double worst_residual = 0;
};

// 300 steps, the store sorted every 25 as coupling::Simulation does.
RunStats dam_break(StoreOrder order) {
  scour::scene::Case c = scour::scene::load_case_text(kCase, "store_order.toml");
  c.fluid.store_order = order;
  Particles<2> p = scour::scene::build_particles<2>(c);
  FluidSolver<2> solver{c.fluid};
  solver.rebuild_neighbours(p);
  Particles<2> scratch;
  std::vector<int> perm;
  RunStats r;
  double t = 0;
  for (int s = 0; s < 300; ++s) {
    if (s > 0 && s % 25 == 0) {
      solver.store_order(p.position, perm);
      p.permute(perm, scratch);
    }
    const double dt = solver.stable_dt(p).first;
    const StepReport rep = solver.step(p, dt, t);
    EXPECT_TRUE(rep.solve.converged) << "step " << s;
    r.iterations += rep.solve.iterations;
    r.worst_residual = std::max(r.worst_residual, rep.solve.residual);
    ++r.steps;
    t += dt;
  }
  return r;
}

}  // namespace

TEST(store_order, cg_ssor_needs_fewer_iterations_in_slice_order) {
  const RunStats slices = dam_break(StoreOrder::Slices), cells = dam_break(StoreOrder::Cells);
  ASSERT_EQ(slices.steps, cells.steps);
  // Both meet the solver's tolerance (1e-8 by default) on every step ...
  EXPECT_LE(slices.worst_residual, 1e-8);
  EXPECT_LE(cells.worst_residual, 1e-8);
  // ... and the slices take fewer iterations for it.
  EXPECT_LT(slices.iterations, cells.iterations);
  std::printf("cg-ssor iterations in 300 steps: slices %ld, cells %ld\n", slices.iterations, cells.iterations);
}
