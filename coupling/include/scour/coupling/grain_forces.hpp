#pragma once
// Fluid forces on one grain (docs/coupling.md §2): the drag closure of Di Felice (1994)
// with the Dallavalle drag coefficient, and the 2D voidage. Pure functions.
#include <Eigen/Core>

namespace scour::coupling {

// Dallavalle (1948): C_d = (0.63 + 4.8 / sqrt(Re))², Re > 0.
double dallavalle_cd(double re);

// Di Felice (1994) voidage exponent: χ = 3.7 − 0.65 exp(−(1.5 − log10 Re)² / 2).
double di_felice_chi(double re);

// Drag on a sphere of diameter d in a fluid of density rho and kinematic viscosity nu, for
// the slip velocity u_s = u_fluid − v_grain at voidage eps (Di Felice 1994):
//   Re = eps |u_s| d / nu,  F = ½ rho C_d(Re) (π d²/4) eps² |u_s| u_s eps^(−χ(Re)).
// At eps = 1 this is the Dallavalle drag of an isolated sphere. Zero slip: zero force.
template <int D>
Eigen::Matrix<double, D, 1> di_felice_drag(const Eigen::Matrix<double, D, 1>& slip, double d, double rho,
                                           double nu, double eps);

// Voidage around a grain in 2D: each other grain within r_e is a sphere in its lattice cell
// (solid fraction π/6), weighted by the MPS kernel and normalised by the lattice n0:
//   eps = 1 − (π/6) Σ_{j ≠ i} w(r_ij) / n0, clamped to [eps_min, 1].
// An isolated grain has eps = 1; a full lattice of grains 1 − π/6 = 0.48.
// Lift across a grain (Wiberg & Smith 1985, after Chepil 1958): the difference of the dynamic
// pressures at its top and bottom, F_L = ½ rho C_L (π d²/4) (u_top² − u_bottom²), with u the
// fluid velocity along the bed relative to the grain at the top and bottom of the grain.
// Positive: away from the bed. C_L = 0.2 (Wiberg & Smith); 0 switches it off.
double wiberg_smith_lift(double u_top, double u_bottom, double d, double rho, double c_lift);

double voidage_from_grain_pnd(double grain_pnd, double n0, double eps_min = 0.4);

}  // namespace scour::coupling
