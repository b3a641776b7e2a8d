// The order the particle store is sorted into (FluidSolver::store_order, fluid.store_order):
// slices across the longest side put the PPE rows in the order of a line sweeping the flow,
// and cg-ssor, whose preconditioner depends on the row order, converges in fewer iterations
// there than in the neighbour-grid cell order (arbitrary inside a cell). The solution meets
// the same tolerance in either order.
#include "scour/fluid/fluid_solver.hpp"
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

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
      solver.store_order(p, perm);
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

// Slices across the longest side of the water, not of the tank: the 0.2 m x 0.4 m column in
// the 1 m x 0.6 m tank is sorted by height, a layer along the floor by x.
TEST(store_order, slices_run_across_the_longest_side_of_the_water) {
  for (const bool layer : {false, true}) {
    std::string text = kCase;
    if (layer) text.replace(text.find("max = [0.2, 0.4]"), 16, "max = [1.0, 0.1]");
    const scour::scene::Case c = scour::scene::load_case_text(text, "store_order.toml");
    const Particles<2> p = scour::scene::build_particles<2>(c);
    FluidSolver<2> solver{c.fluid};
    solver.rebuild_neighbours(p);
    std::vector<int> order;
    solver.store_order(p, order);
    ASSERT_EQ(order.size(), p.size());
    const int axis = layer ? 0 : 1;
    const double h = FluidSolver<2>::kStoreSlice * c.fluid.spacing;
    for (std::size_t k = 1; k < order.size(); ++k) {
      const double a = p.position[static_cast<std::size_t>(order[k - 1])][axis];
      const double b = p.position[static_cast<std::size_t>(order[k])][axis];
      // In slices h thick: no particle comes after one more than a slice above it.
      ASSERT_LT(a, b + h) << (layer ? "layer" : "column") << ", entry " << k;
    }
    std::vector<int> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], static_cast<int>(k)) << "not a permutation";
    // The grid's candidate runs go across the slices (NeighbourGrid::set_run_axis).
    EXPECT_EQ(FluidSolver<2>::slice_axis(p), axis);
    EXPECT_EQ(solver.grid().run_axis(), 1 - axis);
  }
  // In cell order they go along x, as before the slices.
  scour::scene::Case c = scour::scene::load_case_text(kCase, "store_order.toml");
  c.fluid.store_order = StoreOrder::Cells;
  const Particles<2> p = scour::scene::build_particles<2>(c);
  FluidSolver<2> solver{c.fluid};
  solver.rebuild_neighbours(p);
  EXPECT_EQ(solver.grid().run_axis(), 0);
}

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
