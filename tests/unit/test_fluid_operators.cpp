// MPS operators on a perfect lattice (PAPER.md §2): weight, PND, gradient, Laplacian, λ.
#include "scour/fluid/kernel.hpp"
#include "scour/fluid/neighbour_grid.hpp"
#include "scour/fluid/operators.hpp"
#include "scour/fluid/ppe.hpp"

#include "../support/lattice.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace scour::fluid;
using scour::testing::centre_index;
using scour::testing::lattice2;
using scour::testing::neighbours;

TEST(fluid_kernel, weight_is_eq4) {
  EXPECT_DOUBLE_EQ(weight(0.5, 2.0), 3.0);
  EXPECT_DOUBLE_EQ(weight(2.0, 2.0), 0.0);
  EXPECT_DOUBLE_EQ(weight(2.5, 2.0), 0.0);
}

TEST(fluid_kernel, lattice_reference_2d_by_hand) {
  // r_e = 2.1 l0: 4 neighbours at l0, 4 at √2 l0, 4 at 2 l0 (√5 l0 > 2.1 l0).
  const double l0 = 0.01;
  const LatticeReference r = lattice_reference<2>(2.1 * l0, l0);
  const double w1 = 2.1 - 1, w2 = 2.1 / std::sqrt(2.0) - 1, w3 = 2.1 / 2 - 1;
  EXPECT_EQ(r.neighbours, 12);
  EXPECT_NEAR(r.n0, 4 * (w1 + w2 + w3), 1e-12);
  const double l2 = 4 * (w1 * 1 + w2 * 2 + w3 * 4) * l0 * l0 / r.n0;
  EXPECT_NEAR(r.lambda, l2, 1e-15);
}

TEST(fluid_operators, pnd_of_full_lattice_is_n0) {
  const double l0 = 0.01;
  for (double ratio : {2.1, 3.1}) {
    const auto x = lattice2(6, l0);
    const auto nl = neighbours(x, 3.6 * l0);
    std::vector<double> n(x.size());
    particle_number_density<2>(x, nl, ratio * l0, l0, n);
    const LatticeReference ref = lattice_reference<2>(ratio * l0, l0);
    EXPECT_NEAR(n[centre_index(6)], ref.n0, 1e-12 * ref.n0) << "r_e = " << ratio;
  }
}

TEST(fluid_operators, pnd_3d_full_lattice_is_n0) {
  const double l0 = 0.02;
  std::vector<Vec<3>> x;
  const int m = 4;
  for (int k = -m; k <= m; ++k)
    for (int j = -m; j <= m; ++j)
      for (int i = -m; i <= m; ++i) x.emplace_back(i * l0, j * l0, k * l0);
  NeighbourGrid<3> g;
  g.build(std::span<const Vec<3>>(x), 3.1 * l0, Vec<3>::Constant(-m * l0), Vec<3>::Constant(m * l0));
  std::vector<double> n(x.size());
  particle_number_density<3>(x, g.list(), 2.1 * l0, l0, n);
  const std::size_t c = static_cast<std::size_t>(((2 * m + 1) * m + m) * (2 * m + 1) + m);
  EXPECT_NEAR(n[c], lattice_reference<3>(2.1 * l0, l0).n0, 1e-10);
}

TEST(fluid_operators, gradient_of_linear_field_is_exact_on_lattice) {
  const double l0 = 0.01, re = 2.1 * l0;
  const auto x = lattice2(5, l0);
  const auto nl = neighbours(x, re);
  const double gx = 3.0, gy = -7.5;
  std::vector<double> phi(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) phi[i] = 2.0 + gx * x[i][0] + gy * x[i][1];
  std::vector<std::uint8_t> all(x.size(), 1);
  std::vector<Vec<2>> g(x.size());
  const double n0 = lattice_reference<2>(re, l0).n0;
  gradient<2>(x, nl, phi, all, all, re, n0, l0, Gradient::Paper, g);
  const auto c = centre_index(5);
  EXPECT_NEAR(g[c][0], gx, 1e-9);
  EXPECT_NEAR(g[c][1], gy, 1e-9);
  // The p̂ (min) form differs from the exact gradient by (φ_i - φ̂_i) Σ r_ij w / r², which
  // vanishes on a symmetric lattice.
  gradient<2>(x, nl, phi, all, all, re, n0, l0, Gradient::Min, g);
  EXPECT_NEAR(g[c][0], gx, 1e-9);
  EXPECT_NEAR(g[c][1], gy, 1e-9);
}

TEST(fluid_operators, min_gradient_is_repulsive) {
  // A particle surrounded by higher pressure only: the p̂ form pushes every pair apart,
  // so with one neighbour at lower pressure the paper form and min form differ in sign.
  const double l0 = 0.01, re = 2.1 * l0;
  std::vector<Vec<2>> x{Vec<2>(0, 0), Vec<2>(l0, 0)};
  const auto nl = neighbours(x, re);
  std::vector<double> phi{10.0, 4.0};
  std::vector<std::uint8_t> all(2, 1);
  std::vector<Vec<2>> g(2);
  gradient<2>(x, nl, phi, all, all, re, 1.0, l0, Gradient::Paper, g);
  EXPECT_LT(g[0][0], 0.0);  // pressure falls towards +x
  gradient<2>(x, nl, phi, all, all, re, 1.0, l0, Gradient::Min, g);
  EXPECT_DOUBLE_EQ(g[0][0], 0.0);  // φ_j - φ̂_i = 0 for the only neighbour
  // Particle 1 (lower pressure) is pushed away from 0: force -∇p/ρ along +x.
  EXPECT_LT(g[1][0], 0.0);
}

TEST(fluid_operators, laplacian_of_quadratic_is_exact_on_lattice) {
  const double l0 = 0.01;
  for (double ratio : {2.1, 3.1}) {
    const double re = ratio * l0;
    const auto x = lattice2(6, l0);
    const auto nl = neighbours(x, re);
    const LatticeReference ref = lattice_reference<2>(re, l0);
    std::vector<double> phi(x.size());
    // ∇²(a x² + b y² + c x y + d x) = 2a + 2b
    for (std::size_t i = 0; i < x.size(); ++i)
      phi[i] = 4.0 * x[i][0] * x[i][0] + 1.5 * x[i][1] * x[i][1] + 9.0 * x[i][0] * x[i][1] + 2.0 * x[i][0];
    std::vector<std::uint8_t> all(x.size(), 1);
    std::vector<double> lap(x.size());
    laplacian<2>(x, nl, phi, all, all, re, ref.n0, ref.lambda, l0, lap);
    EXPECT_NEAR(lap[centre_index(6)], 2 * 4.0 + 2 * 1.5, 1e-9) << "r_e = " << ratio;
    // Vector form: the Laplacian of u = (φ, 0).
    std::vector<Vec<2>> u(x.size()), lu(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) u[i] = Vec<2>(phi[i], 0.0);
    laplacian<2>(x, nl, u, all, re, ref.n0, ref.lambda, l0, lu);
    EXPECT_NEAR(lu[centre_index(6)][0], 11.0, 1e-9);
    EXPECT_NEAR(lu[centre_index(6)][1], 0.0, 1e-12);
  }
}

TEST(fluid_operators, divergence_of_linear_field_is_exact_on_lattice) {
  const double l0 = 0.01, re = 2.1 * l0;
  const auto x = lattice2(5, l0);
  const auto nl = neighbours(x, re);
  std::vector<Vec<2>> u(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) u[i] = Vec<2>(2.0 * x[i][0] + 1.0, -0.5 * x[i][1] + 3.0 * x[i][0]);
  std::vector<std::uint8_t> all(x.size(), 1);
  std::vector<double> div(x.size());
  divergence<2>(x, nl, u, all, re, lattice_reference<2>(re, l0).n0, l0, div);
  EXPECT_NEAR(div[centre_index(5)], 1.5, 1e-9);
}

TEST(fluid_operators, cmps_gradient_conserves_momentum) {
  // Khayyer & Gotoh (2008): with (p_i + p_j) - (p̂_i + p̂_j) the pair terms are antisymmetric,
  // so the pressure forces of a cluster sum to zero; the p̂ (min) form does not.
  const double l0 = 0.01, re = 2.1 * l0;
  std::vector<Vec<2>> x;
  std::vector<double> phi;
  unsigned s = 12345;
  auto rnd = [&] { s = s * 1103515245u + 12345u; return (s >> 8) / double(1u << 24); };
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) {
      x.emplace_back((i + 0.3 * (rnd() - 0.5)) * l0, (j + 0.3 * (rnd() - 0.5)) * l0);
      phi.push_back(1000.0 * rnd());
    }
  const auto nl = neighbours(x, re);
  std::vector<std::uint8_t> all(x.size(), 1);
  std::vector<Vec<2>> g(x.size());
  const double n0 = lattice_reference<2>(re, l0).n0;
  gradient<2>(x, nl, phi, all, all, re, n0, l0, Gradient::Cmps, g);
  Vec<2> sum = Vec<2>::Zero();
  double scale = 0;
  for (const auto& v : g) sum += v, scale += v.norm();
  EXPECT_LT(sum.norm(), 1e-10 * scale);
  gradient<2>(x, nl, phi, all, all, re, n0, l0, Gradient::Min, g);
  sum.setZero();
  for (const auto& v : g) sum += v;
  EXPECT_GT(sum.norm(), 1e-3 * scale);
}

TEST(fluid_operators, batched_sums_match_pair_by_pair_sums_on_long_disordered_rows) {
  // The operators and the PPE assembly sum a row in batches of 64 pairs (pair_batch.hpp),
  // the pairs out of reach dropped without a branch. On disordered particles, with a list
  // radius (skin included) that puts 90-150 candidates in a row, each result must be the sum
  // written pair by pair here from eqs. (2)-(4): a pair lost or counted twice at a batch's
  // edge, or one out of reach let in, is far outside the 1e-12 relative tolerance.
  const double l0 = 0.01, re = 5.0 * l0, list_radius = 6.5 * l0;
  std::vector<Vec<2>> x;
  std::vector<Vec<2>> u;
  std::vector<double> phi;
  unsigned s = 777;
  auto rnd = [&] { s = s * 1103515245u + 12345u; return (s >> 8) / double(1u << 24); };
  for (int j = 0; j < 24; ++j)
    for (int i = 0; i < 24; ++i) {
      x.emplace_back((i + 0.4 * (rnd() - 0.5)) * l0, (j + 0.4 * (rnd() - 0.5)) * l0);
      u.emplace_back(rnd() - 0.5, rnd() - 0.5);
      phi.push_back(1000.0 * rnd());
    }
  const std::size_t n = x.size();
  const auto nl = neighbours(x, list_radius);
  std::size_t longest = 0;
  for (std::size_t i = 0; i < n; ++i) longest = std::max(longest, nl.of(i).size());
  ASSERT_GT(longest, 2u * 64u);  // rows span more than two batches
  std::vector<std::uint8_t> all(n, 1), some(n, 0);
  for (std::size_t i = 0; i < n; i += 3) some[i] = 1;  // the gradient uses every third
  const LatticeReference ref = lattice_reference<2>(re, l0);
  auto w_of = [&](double r2) { return weight(std::max(std::sqrt(r2), kMinDistanceRatio * l0), re); };
  auto close = [](double got, double want, double scale) { return std::abs(got - want) <= 1e-12 * scale; };

  std::vector<double> pnd(n);
  particle_number_density<2>(x, nl, re, l0, pnd);
  std::vector<Vec<2>> lap(n), grad(n);
  laplacian<2>(x, nl, u, all, re, ref.n0, ref.lambda, l0, lap);
  gradient<2>(x, nl, phi, some, all, re, ref.n0, l0, Gradient::Min, grad);
  int in_reach_dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double n_i = 0, scale_g = 0;
    Vec<2> l_i = Vec<2>::Zero(), g_i = Vec<2>::Zero();
    double p_min = phi[i];
    for (int j : nl.of(i))
      if (some[j] && (x[j] - x[i]).squaredNorm() < re * re) p_min = std::min(p_min, phi[j]);
    for (int j : nl.of(i)) {
      const Vec<2> rij = x[j] - x[i];
      const double r2 = rij.squaredNorm();
      if (r2 >= re * re) {
        ++in_reach_dropped;
        continue;
      }
      const double w = w_of(r2), r = std::max(std::sqrt(r2), kMinDistanceRatio * l0);
      n_i += w;
      l_i += (u[j] - u[i]) * w;
      if (some[j]) {
        g_i += ((phi[j] - p_min) / (r * r) * w) * rij;
        scale_g += std::abs((phi[j] - p_min) / r * w);
      }
    }
    l_i *= 2.0 * 2 / (ref.lambda * ref.n0);
    g_i *= 2 / ref.n0;
    ASSERT_TRUE(close(pnd[i], n_i, n_i)) << "PND of " << i << ": " << pnd[i] << " vs " << n_i;
    for (int a = 0; a < 2; ++a) {
      ASSERT_TRUE(close(lap[i][a], l_i[a], 2.0 * 2 / (ref.lambda * ref.n0) * n_i)) << "Laplacian of " << i;
      ASSERT_TRUE(close(grad[i][a], g_i[a], 2 / ref.n0 * scale_g + 1e-300)) << "gradient of " << i;
    }
  }
  EXPECT_GT(in_reach_dropped, static_cast<int>(n));  // the skin is there: pairs were dropped

  // The PPE matrix: -coefficient w_ij off the diagonal for unknown neighbours, the sum over
  // unknown and Dirichlet ones (plus the compressibility term) on it; dummies (neither) out.
  std::vector<std::uint8_t> unknown(n, 1), dirichlet(n, 0);
  for (std::size_t i = 0; i < n; i += 5) unknown[i] = 0, dirichlet[i] = 1;
  for (std::size_t i = 2; i < n; i += 11) unknown[i] = 0, dirichlet[i] = 0;
  std::vector<double> density(n, 1000.0);
  PpeInput in;
  in.re = re;
  in.n0_lap = ref.n0;
  in.lambda = ref.lambda;
  in.n0_source = ref.n0;
  in.dt = 1e-4;
  in.l0 = l0;
  in.compressibility = 4.5e-10;
  PpeSystem sys;
  assemble_ppe<2>(x, nl, unknown, dirichlet, density, pnd, {}, in, sys);
  const double coef = 2.0 * 2 / (ref.lambda * ref.n0);
  for (std::size_t i = 0; i < n; ++i) {
    const int k = sys.unknown_of[i];
    if (k < 0) continue;
    double diag = density[i] * in.compressibility / (in.dt * in.dt);
    for (int j : nl.of(i)) {
      const double r2 = (x[j] - x[i]).squaredNorm();
      if (r2 >= re * re || !(unknown[j] || dirichlet[j])) continue;
      const double a = coef * w_of(r2);
      diag += a;
      if (unknown[j]) {
        ASSERT_TRUE(close(sys.A.coeff(k, sys.unknown_of[j]), -a, a)) << "A(" << i << ", " << j << ")";
      }
    }
    ASSERT_TRUE(close(sys.A.coeff(k, k), diag, diag)) << "diagonal of " << i;
  }
}

// The held pressure of free-surface particles (SurfacePressure::Hydrostatic): the weight of the
// half spacing of water above a level surface, nothing on a vertical face or an underside or at
// a wall, and it follows gravity's direction, not the axes.
TEST(fluid_operators, surface_pressure_is_the_weight_of_half_a_spacing_above_a_level_surface) {
  const double l0 = 0.01, re = 2.1 * l0, rho = 1000, g = 9.81;
  const int m = 6;
  const auto x = lattice2(m, l0);
  const auto nl = neighbours(x, 3.6 * l0);
  std::vector<std::uint8_t> surface(x.size(), 0);
  auto at = [&](int i, int j) { return static_cast<std::size_t>((j + m) * (2 * m + 1) + (i + m)); };
  for (int k = -m; k <= m; ++k) surface[at(k, m)] = surface[at(m, k)] = surface[at(k, -m)] = 1;  // top, right, bottom
  const std::vector<double> density(x.size(), rho);
  std::vector<std::uint8_t> moving(x.size(), 1);
  std::vector<double> p(x.size(), -1.0);
  surface_pressure<2>(x, nl, re, l0, surface, moving, density, Vec<2>(0, -g), p);
  const double half = rho * g * l0 / 2;
  for (int k = -(m - 3); k <= m - 3; ++k) {  // away from the corners by more than r_e
    EXPECT_NEAR(p[at(k, m)], half, 1e-12 * half) << "top, i = " << k;
    EXPECT_LE(p[at(m, k)], 1e-12 * half) << "right face, j = " << k;
    EXPECT_EQ(p[at(k, -m)], 0.0) << "underside, i = " << k;
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!surface[i]) {
      EXPECT_EQ(p[i], 0.0) << "interior particle " << i;
    }
    EXPECT_GE(p[i], 0.0);
    EXPECT_LE(p[i], half * (1 + 1e-12));
  }
  // Gravity along -x: the right face is now the upper surface, the top a vertical face.
  surface_pressure<2>(x, nl, re, l0, surface, moving, density, Vec<2>(-g, 0), p);
  for (int k = -(m - 3); k <= m - 3; ++k) {
    EXPECT_NEAR(p[at(m, k)], half, 1e-12 * half) << "right face, j = " << k;
    EXPECT_LE(p[at(k, m)], 1e-12 * half) << "top, i = " << k;
  }
  // A surface particle that does not move (a wall) holds nothing.
  moving[at(0, m)] = 0;
  surface_pressure<2>(x, nl, re, l0, surface, moving, density, Vec<2>(0, -g), p);
  EXPECT_EQ(p[at(0, m)], 0.0);
  EXPECT_NEAR(p[at(1, m)], half, 1e-12 * half);
}

// The extrapolated surface pressure (SurfacePressure::Extrapolated): from the last step's field,
// a linear hydrostatic one gives the weight of the half spacing above a level surface exactly,
// whatever gravity's size; a uniform field (free fall) and a field that varies only along the
// surface give nothing.
TEST(fluid_operators, extrapolated_surface_pressure_vanishes_half_a_spacing_beyond_the_centre) {
  const double l0 = 0.01, re = 2.1 * l0;
  const int m = 6;
  const auto x = lattice2(m, l0);
  const auto nl = neighbours(x, 3.6 * l0);
  std::vector<std::uint8_t> surface(x.size(), 0), moving(x.size(), 1), has_p(x.size(), 1);
  auto at = [&](int i, int j) { return static_cast<std::size_t>((j + m) * (2 * m + 1) + (i + m)); };
  for (int k = -m; k <= m; ++k) surface[at(k, m)] = 1;  // the top row
  const double top = m * l0 + l0 / 2;                     // the water's surface
  std::vector<double> field(x.size()), p(x.size(), -1.0);
  for (const double rho_g : {9810.0, 3000.0}) {
    for (std::size_t i = 0; i < x.size(); ++i) field[i] = rho_g * (top - x[i][1]);
    surface_pressure_extrapolated<2>(x, nl, re, l0, surface, moving, has_p, field, p);
    const double half = rho_g * l0 / 2;
    for (int k = -(m - 3); k <= m - 3; ++k)  // away from the corners, where the normal tilts
      EXPECT_NEAR(p[at(k, m)], half, 1e-9 * half) << "rho g = " << rho_g << ", i = " << k;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!surface[i]) {
        EXPECT_EQ(p[i], 0.0);
      }
      EXPECT_LE(p[i], half * (1 + 1e-9));
    }
  }
  for (std::size_t i = 0; i < x.size(); ++i) field[i] = 250.0;  // no gradient: free fall
  surface_pressure_extrapolated<2>(x, nl, re, l0, surface, moving, has_p, field, p);
  for (int k = -(m - 3); k <= m - 3; ++k) EXPECT_NEAR(p[at(k, m)], 0.0, 1e-9) << "uniform field, i = " << k;
  for (std::size_t i = 0; i < x.size(); ++i) field[i] = 5000.0 * x[i][0];  // varies along the surface only
  surface_pressure_extrapolated<2>(x, nl, re, l0, surface, moving, has_p, field, p);
  for (int k = -(m - 3); k <= m - 3; ++k) EXPECT_NEAR(p[at(k, m)], 0.0, 1e-9) << "tangential field, i = " << k;
  moving[at(0, m)] = 0;  // a wall particle holds nothing
  for (std::size_t i = 0; i < x.size(); ++i) field[i] = 9810.0 * (top - x[i][1]);
  surface_pressure_extrapolated<2>(x, nl, re, l0, surface, moving, has_p, field, p);
  EXPECT_EQ(p[at(0, m)], 0.0);
}
