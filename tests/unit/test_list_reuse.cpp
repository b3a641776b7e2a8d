// The fluid step reuses the neighbour list of an earlier step while no particle has moved by
// half the skin and the store is unchanged (FluidSolver::list_still_valid): the results must
// be those of a list built fresh every step, bit for bit, and a changed store must rebuild.
#include "scour/fluid/fluid_solver.hpp"
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

using namespace scour::fluid;

namespace {

// A small dam break: the column collapses, so particles move by the skin within a few steps.
const char* kCase = R"(
[time]
end = 1.0
[particles]
spacing = 0.02
[[tank]]
min = [0.0, 0.0]
max = [0.6, 0.4]
[[water]]
min = [0.0, 0.0]
max = [0.2, 0.3]
)";

struct Tank {
  scour::scene::Case c = scour::scene::load_case_text(kCase, "reuse.toml");
  Particles<2> p = scour::scene::build_particles<2>(c);
  FluidSolver<2> solver{c.fluid};
  Tank() { solver.rebuild_neighbours(p); }
};

}  // namespace

TEST(list_reuse, reused_list_gives_the_bits_of_a_fresh_one) {
  Tank reused, fresh;
  const double dt = 0.5 * reused.solver.stable_dt(reused.p).first;
  int builds = 0;
  const int steps = 400;
  for (int s = 0; s < steps; ++s) {
    builds += reused.solver.step(reused.p, dt, s * dt).grid_builds;
    fresh.solver.rebuild_neighbours(fresh.p);  // a list at the step's own positions
    fresh.solver.step(fresh.p, dt, s * dt);
  }
  // The reused list was rebuilt (here by the check after the prediction), but not every step.
  EXPECT_GT(builds, 0);
  EXPECT_LT(builds, steps);
  ASSERT_EQ(reused.p.size(), fresh.p.size());
  double moved = 0;
  for (std::size_t i = 0; i < reused.p.size(); ++i) {
    ASSERT_EQ(reused.p.position[i], fresh.p.position[i]) << "particle " << i;
    ASSERT_EQ(reused.p.velocity[i], fresh.p.velocity[i]) << "particle " << i;
    ASSERT_EQ(reused.p.pressure[i], fresh.p.pressure[i]) << "particle " << i;
    moved = std::max(moved, reused.p.velocity[i].norm());
  }
  EXPECT_GT(moved, 0.5) << "the column must have started to collapse (m/s)";
  std::printf("%d list builds in %d steps\n", builds, steps);
}

TEST(list_reuse, a_changed_store_or_a_long_move_rebuilds) {
  Tank r;
  const double dt = 0.2 * r.solver.stable_dt(r.p).first;
  r.solver.step(r.p, dt, 0.0);
  EXPECT_EQ(r.solver.step(r.p, dt, dt).grid_builds, 0) << "nothing moved far: the list is reused";
  // A kind changes (erosion makes a wall particle sediment, or a dummy a surface one).
  std::size_t wall = 0;
  while (r.p.kind[wall] != Kind::WallSurface) ++wall;
  r.p.kind[wall] = Kind::Dummy;
  EXPECT_GE(r.solver.step(r.p, dt, 2 * dt).grid_builds, 1) << "kind changed";
  EXPECT_EQ(r.solver.step(r.p, dt, 3 * dt).grid_builds, 0);
  // A flag the build reads changes.
  r.p.flags[wall] |= flag::movable_bed;
  EXPECT_GE(r.solver.step(r.p, dt, 4 * dt).grid_builds, 1) << "movable-bed flag changed";
  // A fixed particle is moved by more than half the skin (another solver moved it).
  r.p.position[wall][1] += 0.6 * r.c.fluid.skin * r.c.fluid.spacing;
  EXPECT_GE(r.solver.step(r.p, dt, 5 * dt).grid_builds, 1) << "moved by more than half the skin";
  // The store is reordered: same particles, other order.
  std::vector<int> order(r.p.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::swap(order[0], order[1]);
  Particles<2> scratch;
  r.p.permute(order, scratch);
  EXPECT_GE(r.solver.step(r.p, dt, 6 * dt).grid_builds, 1) << "store reordered";
}
