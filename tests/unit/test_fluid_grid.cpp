// Neighbour grid against brute force (DESIGN.md: one pair list per step for all operators).
#include "scour/fluid/neighbour_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace scour::fluid;

namespace {
// Random points in a box of unequal sides (so that the cells along each axis differ in
// number), the candidate runs along run_axis.
template <int D>
void check_against_brute_force(std::size_t n, double cutoff, unsigned seed, int run_axis = 0,
                               Vec<D> box = Vec<D>::Zero()) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (box.isZero())
    for (int k = 0; k < D; ++k) box[k] = 1.0 - 0.2 * k;
  std::vector<Vec<D>> x(n);
  for (auto& p : x)
    for (int k = 0; k < D; ++k) p[k] = box[k] * u(rng);
  std::vector<std::uint8_t> skip(n, 0);
  for (std::size_t i = 0; i < n; i += 7) skip[i] = 1;
  NeighbourGrid<D> g;
  g.set_run_axis(run_axis);
  EXPECT_EQ(g.run_axis(), run_axis);
  // A sparse build first: the dense one below must grow the grid's scratch rows, not overrun them.
  g.build(std::span<const Vec<D>>(x.data(), 10), cutoff, Vec<D>::Zero(), box);
  const double short_cutoff = 0.7 * cutoff;  // the short list (the PND radius's)
  g.build(std::span<const Vec<D>>(x), cutoff, Vec<D>::Zero(), box, skip, {}, short_cutoff);
  std::size_t pairs = 0, short_pairs = 0;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<int> expect, expect_short;  // increasing index order, as the rows must be
    if (!skip[i])
      for (std::size_t j = 0; j < n; ++j) {
        const double d2 = (x[j] - x[i]).squaredNorm();
        if (j == i || skip[j]) continue;
        if (d2 < cutoff * cutoff) expect.push_back(static_cast<int>(j));
        if (d2 < short_cutoff * short_cutoff) expect_short.push_back(static_cast<int>(j));
      }
    const auto got = g.list().of(i);
    ASSERT_EQ(std::vector<int>(got.begin(), got.end()), expect) << "particle " << i;
    const auto got_short = g.short_list().of(i);
    ASSERT_EQ(std::vector<int>(got_short.begin(), got_short.end()), expect_short) << "particle " << i;
    pairs += expect.size();
    short_pairs += expect_short.size();
  }
  EXPECT_EQ(g.list().pairs(), pairs);
  EXPECT_EQ(g.short_list().pairs(), short_pairs);
  EXPECT_GT(short_pairs, n);  // the test is not vacuous
  EXPECT_LT(short_pairs, pairs);
  // Without a short cutoff the short list is the full one.
  g.build(std::span<const Vec<D>>(x), cutoff, Vec<D>::Zero(), box, skip);
  EXPECT_EQ(&g.short_list(), &g.list());
}
}  // namespace

TEST(fluid_grid, matches_brute_force_2d) { check_against_brute_force<2>(1500, 0.05, 1); }
TEST(fluid_grid, matches_brute_force_3d) { check_against_brute_force<3>(1500, 0.12, 2); }
// The run axis changes the order the candidates are scanned in, not the lists.
TEST(fluid_grid, matches_brute_force_with_runs_along_y_2d) { check_against_brute_force<2>(1500, 0.05, 3, 1); }
TEST(fluid_grid, matches_brute_force_with_runs_along_y_and_z_3d) {
  check_against_brute_force<3>(1500, 0.12, 4, 1);
  check_against_brute_force<3>(1500, 0.12, 5, 2);
}
// One cell across the run axis (each window is a single cell), and one cell along the other
// (each window holds every particle of its line).
TEST(fluid_grid, matches_brute_force_in_a_strip_one_cell_thick) {
  check_against_brute_force<2>(400, 0.05, 6, 1, Vec<2>(1.0, 0.04));
  check_against_brute_force<2>(400, 0.05, 7, 0, Vec<2>(1.0, 0.04));
}
TEST(fluid_grid, rejects_a_run_axis_out_of_range) {
  NeighbourGrid<2> g;
  EXPECT_THROW(g.set_run_axis(2), std::invalid_argument);
  EXPECT_THROW(g.set_run_axis(-1), std::invalid_argument);
  EXPECT_EQ(g.run_axis(), 0);
}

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
  // The order is by cell with x fastest whatever axis the grid's runs go along (the store
  // order `cells` keeps its bits). Particle 1 on the bottom row of cells, far right; 2 in
  // the first column, half way up: x fastest puts 1 first, y fastest would put 2 first.
  g.set_run_axis(1);
  g.build(std::span<const Vec<2>>(x), 0.1, Vec<2>::Zero(), Vec<2>::Ones());
  x[1] = Vec<2>(0.95, 0.05);
  x[2] = Vec<2>(0.05, 0.5);
  g.cell_order(x, order);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2}));
}

TEST(fluid_grid, slice_order_sorts_by_slices_across_an_axis) {
  std::vector<Vec<2>> x{Vec<2>(0.9, 0.1), Vec<2>(0.05, 0.4), Vec<2>(0.05, 0.0), Vec<2>(0.5, 0.2)};
  NeighbourGrid<2> g;
  std::vector<int> order;
  g.build(std::span<const Vec<2>>(x), 0.1, Vec<2>::Zero(), Vec<2>(1.0, 1.0));
  // Across x, 0.1 thick (0.9 -> 9, 0.05 -> 0, 0.5 -> 5); 1 before 2 (a tie keeps index order).
  g.slice_order(x, 0, 0.1, order);
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3, 0}));
  // Across y (0.1 -> 1, 0.4 -> 4, 0.0 -> 0, 0.2 -> 2).
  g.slice_order(x, 1, 0.1, order);
  EXPECT_EQ(order, (std::vector<int>{2, 0, 3, 1}));
  EXPECT_THROW(g.slice_order(x, 0, 0.0, order), std::invalid_argument);
  EXPECT_THROW(g.slice_order(x, 2, 0.1, order), std::invalid_argument);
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

// The 2D candidate scan four at a time (AVX2) and one at a time give the same lists, entry for
// entry: also for coincident particles (distance 0, not self) and pairs exactly at either cutoff
// (out, as `<` wants). Without AVX2 both builds take the scalar scan and the test still holds.
TEST(fluid_grid, vector_and_scalar_scans_give_the_same_lists) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double cutoff = 0.0625, short_cutoff = 0.03125;  // powers of two: exact distances below
  // On a grid of 2^-12 m (inside the box), so that the shifts below and the distances are exact.
  auto q = [&]() { return std::floor(u(rng) * 3800.0) / 4096.0; };
  std::vector<Vec<2>> x(3000);
  for (auto& p : x) p = Vec<2>(q(), q());
  for (std::size_t i = 0; i < 200; ++i) x[i + 200] = x[i];                                   // coincident
  for (std::size_t i = 0; i < 100; ++i) x[i + 400] = x[i + 500] + Vec<2>(cutoff, 0.0);        // at the cutoff
  for (std::size_t i = 0; i < 100; ++i) x[i + 600] = x[i + 700] + Vec<2>(0.0, short_cutoff);  // at the short one
  std::vector<std::uint8_t> no_row(x.size(), 0);
  for (std::size_t i = 0; i < x.size(); i += 5) no_row[i] = 1;
  NeighbourGrid<2> vec, scalar;
  scalar.set_vector_scan(false);
  EXPECT_FALSE(scalar.vector_scan());
  vec.build(std::span<const Vec<2>>(x), cutoff, Vec<2>::Zero(), Vec<2>::Ones(), {}, no_row, short_cutoff);
  scalar.build(std::span<const Vec<2>>(x), cutoff, Vec<2>::Zero(), Vec<2>::Ones(), {}, no_row, short_cutoff);
  EXPECT_EQ(vec.list().offset, scalar.list().offset);
  EXPECT_EQ(vec.list().index, scalar.list().index);
  EXPECT_EQ(vec.short_list().offset, scalar.short_list().offset);
  EXPECT_EQ(vec.short_list().index, scalar.short_list().index);
  // The pairs at the cutoffs are out; coincident ones are in.
  auto has = [](const NeighbourList& l, std::size_t i, int j) {
    const auto row = l.of(i);
    return std::find(row.begin(), row.end(), j) != row.end();
  };
  for (std::size_t i = 1; i < 100; ++i) {
    if (no_row[i + 400] || no_row[i + 600] || no_row[i]) continue;
    EXPECT_FALSE(has(vec.list(), i + 400, static_cast<int>(i + 500)));
    EXPECT_FALSE(has(vec.short_list(), i + 600, static_cast<int>(i + 700)));
    EXPECT_TRUE(has(vec.short_list(), i, static_cast<int>(i + 200)));
  }
  EXPECT_GT(vec.list().pairs(), 10 * x.size());  // not vacuous
}
