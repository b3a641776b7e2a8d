// Drag closure of the dem mode (docs/coupling.md §2): Dallavalle coefficient, Di Felice
// voidage function, 2D voidage.
#include "scour/coupling/grain_forces.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace scour::coupling;

TEST(coupling_grain_forces, dallavalle_coefficient) {
  EXPECT_NEAR(dallavalle_cd(1.0), (0.63 + 4.8) * (0.63 + 4.8), 1e-12);
  EXPECT_NEAR(dallavalle_cd(1e4), std::pow(0.63 + 0.048, 2), 1e-12);
  EXPECT_GT(dallavalle_cd(10.0), dallavalle_cd(100.0));  // falls with Re
}

TEST(coupling_grain_forces, di_felice_exponent_peaks_at_re_30) {
  // χ = 3.7 − 0.65 exp(−(1.5 − log10 Re)²/2): 3.05 at Re = 10^1.5, → 3.7 far from it.
  EXPECT_NEAR(di_felice_chi(std::pow(10.0, 1.5)), 3.05, 1e-12);
  EXPECT_NEAR(di_felice_chi(1e8), 3.7, 1e-3);
}

TEST(coupling_grain_forces, isolated_grain_gets_the_dallavalle_drag) {
  const double d = 0.01, rho = 1000, nu = 1e-6, u = 0.5;
  const Eigen::Vector2d slip(0.0, u);
  const Eigen::Vector2d f = di_felice_drag<2>(slip, d, rho, nu, 1.0);
  const double re = u * d / nu;
  const double expected = 0.5 * rho * dallavalle_cd(re) * 0.25 * std::numbers::pi * d * d * u * u;
  EXPECT_NEAR(f.y(), expected, 1e-12 * expected);
  EXPECT_EQ(f.x(), 0.0);
  EXPECT_EQ(di_felice_drag<2>(Eigen::Vector2d::Zero(), d, rho, nu, 1.0).norm(), 0.0);
  // Opposite slip, opposite force; 3D gives the same magnitude.
  EXPECT_NEAR(di_felice_drag<2>(-slip, d, rho, nu, 1.0).y(), -expected, 1e-12 * expected);
  EXPECT_NEAR(di_felice_drag<3>(Eigen::Vector3d(0, 0, u), d, rho, nu, 1.0).z(), expected, 1e-12 * expected);
}

TEST(coupling_grain_forces, denser_suspension_drags_more) {
  const Eigen::Vector2d slip(0.0, 0.1);
  const double f1 = di_felice_drag<2>(slip, 0.01, 1000, 1e-6, 1.0).y();
  const double f6 = di_felice_drag<2>(slip, 0.01, 1000, 1e-6, 0.6).y();
  EXPECT_GT(f6, 2.0 * f1);  // ε^(2−χ) with χ ≈ 3.4 at this Re: 0.6^-1.4 ≈ 2.0, times the Re effect
}

TEST(coupling_grain_forces, voidage_in_2d) {
  EXPECT_EQ(voidage_from_grain_pnd(0.0, 6.5), 1.0);                      // isolated grain
  EXPECT_NEAR(voidage_from_grain_pnd(6.5, 6.5, 0.0), 1.0 - std::numbers::pi / 6.0, 1e-12);  // full lattice
  EXPECT_EQ(voidage_from_grain_pnd(100.0, 6.5), 0.4);                    // clamped
}

TEST(coupling_grain_forces, wiberg_smith_lift_is_the_dynamic_pressure_difference_across_the_grain) {
  const double d = 0.01, rho = 1000, area = 0.25 * std::numbers::pi * d * d;
  // A grain on the bed (u_bottom = 0) under 0.5 m/s: ½ ρ C_L A u² away from the bed.
  EXPECT_NEAR(wiberg_smith_lift(0.5, 0.0, d, rho, 0.2), 0.5 * rho * 0.2 * area * 0.25, 1e-15);
  // Uniform flow: no lift; the velocity's sign does not matter; faster below pulls it down.
  EXPECT_EQ(wiberg_smith_lift(0.3, 0.3, d, rho, 0.2), 0.0);
  EXPECT_EQ(wiberg_smith_lift(-0.5, 0.0, d, rho, 0.2), wiberg_smith_lift(0.5, 0.0, d, rho, 0.2));
  EXPECT_LT(wiberg_smith_lift(0.1, 0.4, d, rho, 0.2), 0.0);
  // Linear in C_L; C_L = 0 switches it off.
  EXPECT_NEAR(wiberg_smith_lift(0.5, 0.1, d, rho, 0.4), 2.0 * wiberg_smith_lift(0.5, 0.1, d, rho, 0.2), 1e-15);
  EXPECT_EQ(wiberg_smith_lift(0.5, 0.1, d, rho, 0.0), 0.0);
}
