// Neighbour grid against brute force (DESIGN.md: one pair list per step for all operators).
#include "scour/fluid/neighbour_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

using namespace scour::fluid;

namespace {
template <int D>
void check_against_brute_force(std::size_t n, double cutoff, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec<D>> x(n);
  for (auto& p : x)
    for (int k = 0; k < D; ++k) p[k] = u(rng);
  std::vector<std::uint8_t> skip(n, 0);
  for (std::size_t i = 0; i < n; i += 7) skip[i] = 1;
  NeighbourGrid<D> g;
  g.build(std::span<const Vec<D>>(x), cutoff, Vec<D>::Zero(), Vec<D>::Ones(), skip);
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::set<int> expect;
    if (!skip[i])
      for (std::size_t j = 0; j < n; ++j)
        if (j != i && !skip[j] && (x[j] - x[i]).squaredNorm() < cutoff * cutoff) expect.insert(static_cast<int>(j));
    const auto got = g.list().of(i);
    std::set<int> got_set(got.begin(), got.end());
    ASSERT_EQ(got.size(), got_set.size()) << "duplicate neighbour of " << i;
    ASSERT_EQ(got_set, expect) << "particle " << i;
    pairs += expect.size();
  }
  EXPECT_EQ(g.list().pairs(), pairs);
  EXPECT_GT(pairs, n);  // the test is not vacuous
}
}  // namespace

TEST(fluid_grid, matches_brute_force_2d) { check_against_brute_force<2>(1500, 0.05, 1); }
TEST(fluid_grid, matches_brute_force_3d) { check_against_brute_force<3>(1500, 0.12, 2); }

TEST(fluid_grid, clamps_points_outside_the_box) {
  std::vector<Vec<2>> x{Vec<2>(-5, 0.5), Vec<2>(-5.01, 0.5), Vec<2>(0.5, 0.5)};
  NeighbourGrid<2> g;
  g.build(std::span<const Vec<2>>(x), 0.1, Vec<2>::Zero(), Vec<2>::Ones());
  EXPECT_EQ(g.list().of(0).size(), 1u);
  EXPECT_EQ(g.list().of(2).size(), 0u);
}

TEST(fluid_grid, cell_order_is_a_permutation_sorted_by_cell) {
  std::vector<Vec<2>> x{Vec<2>(0.9, 0.9), Vec<2>(0.05, 0.05), Vec<2>(0.5, 0.05)};
  NeighbourGrid<2> g;
  g.build(std::span<const Vec<2>>(x), 0.1, Vec<2>::Zero(), Vec<2>::Ones());
  std::vector<int> order;
  g.cell_order(x, order);
  EXPECT_EQ(order, (std::vector<int>{1, 2, 0}));
  // The order is that of the positions given, not of the build's: particle 0 moved to the
  // first cell (ties keep index order), particle 1 to the top.
  x[0] = Vec<2>(0.01, 0.01);
  x[1] = Vec<2>(0.95, 0.95);
  g.cell_order(x, order);
  EXPECT_EQ(order, (std::vector<int>{0, 2, 1}));
}

TEST(fluid_grid, rowless_particles_are_neighbours_without_a_row) {
  std::vector<Vec<2>> x{Vec<2>(0.1, 0.1), Vec<2>(0.12, 0.1), Vec<2>(0.5, 0.5)};
  std::vector<std::uint8_t> no_row{0, 1, 0};
  NeighbourGrid<2> g;
  g.build(std::span<const Vec<2>>(x), 0.05, Vec<2>::Zero(), Vec<2>::Ones(), {}, no_row);
  ASSERT_EQ(g.list().of(0).size(), 1u);
  EXPECT_EQ(g.list().of(0)[0], 1);
  EXPECT_EQ(g.list().of(1).size(), 0u);
}
