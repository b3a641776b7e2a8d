// Open boundaries (coupling/boundaries.hpp): the inflow generates the prescribed discharge
// with fresh ids and no reallocation; the outflow removes exactly the moving particles past
// the boundary above the level of its table.
#include "scour/coupling/boundaries.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

using namespace scour::coupling;
using scour::fluid::Kind;
using scour::fluid::Particles;
using V = scour::fluid::Vec<2>;
namespace flag = scour::fluid::flag;

namespace {

InflowSpec channel_inflow() {
  InflowSpec s;
  s.x = 0.0;
  s.base = 0.1;
  s.depth = 0.047;  // rounds to 5 rows of 0.01 m
  s.discharge = 0.033;
  return s;
}

// Runs the inflow for `steps` steps of dt with no fluid step in between (the particles
// stand still unless the inflow moves them); returns the total generated.
std::size_t drive(Inflow& in, Particles<2>& p, double dt, int steps, double t0 = 0) {
  Particles<2> before;
  std::size_t made = 0;
  for (int k = 1; k <= steps; ++k) {
    before = p;
    made += in.apply(p, before, t0 + k * dt, dt);
  }
  return made;
}

}  // namespace

TEST(coupling_boundaries, inflow_carries_the_prescribed_discharge) {
  const double l0 = 0.01;
  Inflow in(channel_inflow(), l0);
  EXPECT_EQ(in.rows(), 5);
  EXPECT_NEAR(in.velocity(), 0.033 / 0.05, 1e-12) << "velocity from q and the whole rows";
  Particles<2> p;
  const double dt = 7e-4, T = 1.0;
  const int steps = static_cast<int>(std::lround(T / dt));
  const std::size_t made = drive(in, p, dt, steps);
  // Generated area q T, to within one column (the phase of the last column).
  const double area = static_cast<double>(made) * l0 * l0;
  EXPECT_NEAR(area, 0.033 * steps * dt, in.rows() * l0 * l0);
  EXPECT_EQ(made % 5, 0u) << "whole columns";
  // Columns a spacing apart at the inlet rows, every one moving at the prescribed velocity.
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(p.kind[i], Kind::Water);
    EXPECT_NEAR(p.velocity[i][0], in.velocity(), 1e-12);
    EXPECT_EQ(p.velocity[i][1], 0.0);
    const double row = (p.position[i][1] - 0.1) / l0 - 0.5;
    EXPECT_NEAR(row, std::round(row), 1e-9);
    EXPECT_GE(p.position[i][0], 0.005 - 1e-9) << "no particle upstream of the inlet's first column";
  }
  // Inside the buffer (past it nothing moves them here) the columns are a spacing apart.
  std::vector<double> xs;
  for (std::size_t i = 0; i < p.size(); i += 5)
    if (p.flags[i] & flag::inflow) xs.push_back(p.position[i][0]);
  EXPECT_GE(xs.size(), 3u);
  std::sort(xs.begin(), xs.end());
  for (std::size_t k = 1; k < xs.size(); ++k) EXPECT_NEAR(xs[k] - xs[k - 1], l0, 1e-9);
}

TEST(coupling_boundaries, inflow_gives_fresh_ids_without_reallocating) {
  const double l0 = 0.01;
  Inflow in(channel_inflow(), l0);
  Particles<2> p;
  for (int k = 0; k < 10; ++k) p.add(V(0.5 + k * l0, 0.5), V::Zero(), Kind::Water);
  const std::int64_t first_new = p.next_id;
  p.reserve(p.size() + in.max_generated(0.0, 0.5));
  const auto* data = p.position.data();
  const std::size_t made = drive(in, p, 1e-3, 500);
  EXPECT_GT(made, 0u);
  EXPECT_EQ(p.position.data(), data) << "the reserved store was reallocated";
  std::set<std::int64_t> ids(p.id.begin(), p.id.end());
  EXPECT_EQ(ids.size(), p.size()) << "ids are unique";
  for (std::size_t i = 10; i < p.size(); ++i) EXPECT_GE(p.id[i], first_new);
}

TEST(coupling_boundaries, inflow_buffer_is_prescribed_and_then_released) {
  const double l0 = 0.01;
  InflowSpec s = channel_inflow();
  s.buffer = 3;
  Inflow in(s, l0);
  Particles<2> p;
  // An initial fill inside the buffer (adopted) and one particle downstream of it (not).
  p.add(V(0.005, 0.105), V::Zero(), Kind::Water);
  p.add(V(0.015, 0.105), V::Zero(), Kind::Water);
  p.add(V(0.2, 0.105), V::Zero(), Kind::Water);
  in.adopt(p);
  EXPECT_TRUE(p.flags[0] & flag::inflow);
  EXPECT_FALSE(p.flags[2] & flag::inflow);
  // A "fluid step" that pushed the buffer particles backwards: the inflow overrides it.
  Particles<2> before = p;
  const double dt = 1e-3;
  for (std::size_t i = 0; i < p.size(); ++i) p.position[i][0] -= 0.002, p.velocity[i] = V(-2.0, 0.0);
  in.apply(p, before, dt, dt);
  EXPECT_NEAR(p.position[1][0], 0.015 + in.velocity() * dt, 1e-12);
  EXPECT_NEAR(p.velocity[1][0], in.velocity(), 1e-12);
  EXPECT_NEAR(p.position[2][0], 0.198, 1e-12) << "free water is not touched";
  EXPECT_EQ(p.velocity[2][0], -2.0);
  // Carried past the buffer, a particle becomes ordinary water.
  for (int k = 0; k < 200; ++k) {
    before = p;
    in.apply(p, before, (k + 2) * dt, dt);
  }
  EXPECT_GT(p.position[1][0], s.buffer * l0);
  EXPECT_FALSE(p.flags[1] & flag::inflow);
}

TEST(coupling_boundaries, inflow_generates_only_between_start_and_end) {
  InflowSpec s = channel_inflow();
  s.start = 0.2;
  s.end = 0.5;
  Inflow in(s, 0.01);
  Particles<2> p;
  EXPECT_EQ(drive(in, p, 1e-3, 200), 0u) << "nothing before start";
  const std::size_t during = drive(in, p, 1e-3, 300, 0.2);
  EXPECT_NEAR(during * 1e-4, 0.033 * 0.3, 5 * 1e-4);
  EXPECT_EQ(drive(in, p, 1e-3, 300, 0.5), 0u) << "nothing after end";
}

TEST(coupling_boundaries, bad_inflow_names_the_key) {
  InflowSpec s = channel_inflow();
  s.velocity = 1.0;  // and a discharge
  EXPECT_THROW(
      {
        try {
          Inflow(s, 0.01);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("inflow[].velocity"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
  s = channel_inflow();
  s.depth = 0.001;
  EXPECT_THROW(Inflow(s, 0.01), std::invalid_argument);
}

TEST(coupling_boundaries, level_table_interpolates_and_holds) {
  const std::vector<V> t{V(1.0, 0.4), V(3.0, 0.0), V(4.0, 0.1)};
  EXPECT_EQ(table_value(t, 0.0), 0.4);
  EXPECT_NEAR(table_value(t, 2.0), 0.2, 1e-12);
  EXPECT_NEAR(table_value(t, 3.5), 0.05, 1e-12);
  EXPECT_EQ(table_value(t, 9.0), 0.1);
  OutflowSpec o;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.level = {V(1.0, 0.0), V(1.0, 0.1)};
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(coupling_boundaries, outflow_removes_moving_particles_past_the_boundary_above_the_level) {
  OutflowSpec o;
  o.x = 1.0;
  o.level = {V(0.0, 0.3), V(2.0, 0.1)};
  Particles<2> p;
  p.add(V(1.1, 0.25), V::Zero(), Kind::Water);     // 0: past, above the level at t = 1 (0.2)
  p.add(V(1.1, 0.15), V::Zero(), Kind::Water);     // 1: past, below it
  p.add(V(0.9, 0.25), V::Zero(), Kind::Water);     // 2: before the boundary
  p.add(V(1.1, 0.25), V::Zero(), Kind::Sediment);  // 3: a grain past, above: removed too
  p.add(V(1.1, 0.25), V::Zero(), Kind::WallSurface);  // 4: walls never
  std::vector<std::uint8_t> keep(p.size(), 1);
  EXPECT_EQ(mark_outflow(o, p, 1.0, keep), 2u);
  EXPECT_EQ(keep, (std::vector<std::uint8_t>{0, 1, 1, 0, 1}));
  // Later the level has fallen below particle 1.
  keep.assign(p.size(), 1);
  EXPECT_EQ(mark_outflow(o, p, 2.0, keep), 3u);
  EXPECT_EQ(keep[1], 0);
}

// Sediment that reaches the inflow's buffer zone (a grain thrown upstream onto the piston) is
// marked for removal; the piston's water, free water and sediment outside the zone are not.
TEST(coupling_boundaries, sediment_in_the_inflow_buffer_is_marked_for_removal) {
  const double l0 = 0.01;
  InflowSpec s = channel_inflow();  // x = 0, base 0.1, 5 rows: the zone is 0 <= x <= 0.04, 0.1 <= y <= 0.155
  s.buffer = 4;
  Inflow in(s, l0);
  Particles<2> p;
  p.add(V(0.005, 0.105), V::Zero(), Kind::Water);     // 0: the piston's water
  p.add(V(0.02, 0.12), V::Zero(), Kind::Sediment);    // 1: a grain inside the zone
  p.add(V(0.035, 0.153), V::Zero(), Kind::Sediment);  // 2: on the piston's top row: inside
  p.add(V(0.02, 0.17), V::Zero(), Kind::Sediment);    // 3: above the zone, falling: not yet
  p.add(V(0.06, 0.12), V::Zero(), Kind::Sediment);    // 4: downstream of the zone
  p.add(V(0.02, 0.12), V::Zero(), Kind::WallSurface); // 5: walls never
  in.adopt(p);
  std::vector<std::uint8_t> keep(p.size(), 1);
  keep[2] = 0;  // already marked by another boundary: not counted twice
  EXPECT_EQ(in.mark_sediment(p, keep), 1u);
  EXPECT_EQ(keep, (std::vector<std::uint8_t>{1, 0, 0, 1, 1, 1}));
}
