#pragma once
// MPS differential operators on the shared neighbour list (PAPER.md §2, eqs. 2, 3, 5).
// Pure functions: a field in, a field out. r_e arguments are distances (m), not ratios.
#include "scour/fluid/neighbour_grid.hpp"
#include "scour/fluid/scheme.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <span>

namespace scour::fluid {

// eq. (5): n_i = Σ_j w(|r_ij|), over every neighbour (walls and dummies included).
template <int D>
void particle_number_density(std::span<const Vec<D>> x, const NeighbourList& nl, double re,
                             double l0, std::span<double> n_out);

// Number of neighbours within re (for the count-based free-surface test).
template <int D>
void neighbour_count(std::span<const Vec<D>> x, const NeighbourList& nl, double re,
                     std::span<int> count_out);

// The Dirichlet pressure of the free-surface particles (Scheme::surface_pressure, Hydrostatic):
// the surface lies about l0/2 beyond particle i's centre along its outward normal
//   n̂_i = -Σ_j r_ij w(|r_ij|) / |Σ_j r_ij w(|r_ij|)|   (r_ij = x_j - x_i, every neighbour within re),
// so i carries the weight of that half spacing of water: p_i = ρ_i max(0, -g·n̂_i) l0/2. Zero
// where the surface faces sideways or down, and where i has no neighbour. Writes out[i] for
// the moving surface particles (surface[i] != 0 and moving[i] != 0) and 0 elsewhere: a wall
// particle that the surface test flags (a dry wall above the water) keeps p = 0.
template <int D>
void surface_pressure(std::span<const Vec<D>> x, const NeighbourList& nl, double re, double l0,
                      std::span<const std::uint8_t> surface, std::span<const std::uint8_t> moving,
                      std::span<const double> density, const Vec<D>& g, std::span<double> out);

// The Dirichlet pressure of the free-surface particles (Scheme::surface_pressure, Extrapolated):
// with n̂_i as above, the weighted least-squares slope b_i of the last step's pressure against
// the depth d_j = -r_ij·n̂_i (r_ij = x_j - x_i) over i's neighbours j within re that carry a
// pressure (has_p[j] != 0, weights w(|r_ij|)), and p_i = max(0, b_i l0/2): the pressure half a
// spacing deep on a line of slope b_i that vanishes at the surface (a linear
// hydrostatic field: ρ|g| l0/2; a field without a gradient across the surface, as in free fall:
// 0). Zero where the neighbours span no depth (under a tenth of a spacing). Writes out[i] for
// the moving surface particles and 0 elsewhere.
template <int D>
void surface_pressure_extrapolated(std::span<const Vec<D>> x, const NeighbourList& nl, double re, double l0,
                                   std::span<const std::uint8_t> surface, std::span<const std::uint8_t> moving,
                                   std::span<const std::uint8_t> has_p, std::span<const double> p_last,
                                   std::span<double> out);

// eq. (2): <∇φ>_i = (D/n0) Σ_j (φ_j - φ̂_i) r_ij/|r_ij|² w(|r_ij|), over neighbours j with
// use[j] != 0, for particles i with want[i] != 0. φ̂_i = φ_i (Paper) or the minimum of φ over
// i and its used neighbours (Min).
// corrected: gradient correction GC (Khayyer & Gotoh 2011; written from the method, equation numbers not checked here): the factor D I is
// replaced by the corrective matrix C_i = [(1/n0) Σ_j w r_ij ⊗ r_ij / |r_ij|²]^{-1} over the
// same neighbours, which makes the Paper form exact for linear fields on any arrangement.
// Where that matrix is ill-conditioned (its smallest eigenvalue below gc_min_eigen / D, e.g.
// at a free surface with neighbours on one side only) the uncorrected D I is kept.
// uncorrected (with corrected; optional): also the same gradient with D I for every particle,
// for the work limiter of the correction (Scheme::gradient_correction_limiter).
inline constexpr double kGcMinEigen = 0.3;
template <int D>
using Mat = Eigen::Matrix<double, D, D>;
// Whether GC's moment matrix m = (1/n0) Σ_j w r_ij ⊗ r_ij/|r_ij|² (1/D I on a full lattice)
// is conditioned well enough to invert: D times its smallest eigenvalue above kGcMinEigen.
template <int D>
bool gc_well_posed(const Mat<D>& m) {
  return Eigen::SelfAdjointEigenSolver<Mat<D>>(m, Eigen::EigenvaluesOnly).eigenvalues()[0] * D > kGcMinEigen;
}
template <int D>
void gradient(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const double> phi,
              std::span<const std::uint8_t> use, std::span<const std::uint8_t> want, double re,
              double n0, double l0, Gradient form, std::span<Vec<D>> out, bool corrected = false,
              std::span<Vec<D>> uncorrected = {});

// Divergence in the form of eq. (2): <∇·u>_i = (D/n0) Σ_j (u_j - u_i)·r_ij/|r_ij|² w(|r_ij|),
// over every neighbour (fixed particles carry u = 0), for i with want[i] != 0.
template <int D>
void divergence(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
                std::span<const std::uint8_t> want, double re, double n0, double l0,
                std::span<double> out);

// Rate of change of the PND along the motion (Khayyer & Gotoh 2009, HS source):
//   Dn_i/Dt = Σ_j (dw/dr) (r_ij · u_ij)/|r_ij| = -Σ_j r_e (r_ij · u_ij)/|r_ij|³,
// u_ij = u_j - u_i, over every neighbour inside r_e (fixed particles carry u = 0).
template <int D>
void pnd_rate(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
              std::span<const std::uint8_t> want, double re, double l0, std::span<double> out);

// eq. (3) on a vector field: <∇²u>_i = (2D/(λ n0)) Σ_j (u_j - u_i) w(|r_ij|), for i with
// want[i] != 0, over every neighbour j (fixed particles carry their own u, usually 0).
// `form`: the Laplacian model (laplacian_models.hpp; HigherOrder: the HL kernel with its
// coefficient 2D / sum_r2w_hl).
template <int D>
void laplacian(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
               std::span<const std::uint8_t> want, double re, double n0, double lambda, double l0,
               std::span<Vec<D>> out, Laplacian form = Laplacian::Standard, double sum_r2w_hl = 0);

// The viscous term with a viscosity that varies from particle to particle (the SPS eddy
// viscosity, docs/theory.md "Sub-particle-scale turbulence"):
//   <∇·(ν∇u)>_i = coef Σ_j ν_ij (u_j - u_i) w(|r_ij|),   ν_ij = (ν_i + ν_j)/2,
// coef as in the Laplacian above; a neighbour j with moving[j] == 0 (wall, dummy, grain)
// carries ν_j = ν_i, so that the wall's shear sees the water's eddy viscosity. ν_ij is
// symmetric, so the pair forces cancel (momentum is conserved among equal masses); with a
// uniform ν it is ν times the Laplacian above. Writes the whole term (ν included) for
// want[i] != 0, zero elsewhere.
template <int D>
void viscous_term(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
                  std::span<const double> nu, std::span<const std::uint8_t> want, double re, double n0,
                  double lambda, double l0, std::span<Vec<D>> out, Laplacian form = Laplacian::Standard,
                  double sum_r2w_hl = 0);


// The velocity gradient in the form of eq. (2), for i with want[i] != 0 (zero elsewhere):
//   <∇u>_i = (D/n0) Σ_j (u_j - u_i) ⊗ r_ij/|r_ij|² w(|r_ij|),   (∇u)_ab = ∂u_a/∂x_b,
// over every neighbour (fixed particles carry their own u, usually 0). Exact for a linear
// field where the neighbourhood is a full lattice (Σ_j w r_ij ⊗ r_ij/|r_ij|² = (n0/D) I).
// corrected: the factor D I becomes GC's corrective matrix (as in `gradient` above), which
// makes it exact for linear fields on any arrangement where that matrix is well conditioned,
// so that a rotating or uniformly moving free surface shows no strain.
template <int D>
void velocity_gradient(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Vec<D>> u,
                       std::span<const std::uint8_t> want, double re, double n0, double l0,
                       std::span<Mat<D>> out, bool corrected = false);

// The SPS (Smagorinsky) eddy viscosity of Gotoh, Shibahara & Sakai (2001) from a velocity
// gradient G: ν_t = (C_s Δ)² |S|, S = (G + Gᵀ)/2, |S| = sqrt(2 S:S). `cs_delta` = C_s Δ (m).
template <int D>
double smagorinsky_viscosity(const Mat<D>& grad_u, double cs_delta) {
  const Mat<D> s = 0.5 * (grad_u + grad_u.transpose());
  return cs_delta * cs_delta * std::sqrt(2.0 * s.cwiseAbs2().sum());
}

// The divergence of ν_t (∇u)ᵀ, the part of the SPS stress ∇·(2 ν_t S) that the pair form
// ∇·(ν_t ∇u) of viscous_term leaves out (the isotropic part of the SPS stress goes into the
// pressure): <∇·(ν_t Gᵀ)>_i = (D/n0) Σ_j (ν_t,j G_jᵀ - ν_t,i G_iᵀ) r_ij/|r_ij|² w(|r_ij|),
// over neighbours with moving[j] != 0, for want[i] != 0 (zero elsewhere). Adds to `out`.
template <int D>
void add_transpose_stress(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const Mat<D>> grad_u,
                          std::span<const double> nu_t, std::span<const std::uint8_t> moving, double re,
                          double n0, double l0, std::span<Vec<D>> out);

// eq. (3) on a scalar field, over neighbours j with use[j] != 0.
template <int D>
void laplacian(std::span<const Vec<D>> x, const NeighbourList& nl, std::span<const double> phi,
               std::span<const std::uint8_t> use, std::span<const std::uint8_t> want, double re,
               double n0, double lambda, double l0, std::span<double> out);

// Particle shifting (Fickian; Lind et al. 2012, written in MPS form as by Khayyer, Gotoh &
// Shimizu 2017): δr_i = -α l0² ∇C_i with the concentration gradient
//   ∇C_i = (2D/n0) Σ_j r_ij/|r_ij|² w(|r_ij|)      (C ≡ 1, symmetric form (C_i + C_j)),
// over every neighbour (walls and dummies push water away, as they should). For particles
// with near_surface[i] != 0 only the part tangential to the surface is kept: δr ← (I - n̂n̂ᵀ) δr,
// so the free surface is not smeared outwards. The normal is taken from the wider first
// moment m_i = Σ_j w(r_ij; r_n) r_ij over r_n = re_normal, n̂ = -m/|m|: it follows the
// surface's shape, while ∇C (weighted 1/r² and short-ranged) follows local crowding; with
// n̂ ∥ ∇C the tangential part would always vanish. The displacement is capped at max_shift
// (m). Writes δr for want[i] != 0, zero elsewhere.
template <int D>
void shifting_displacement(std::span<const Vec<D>> x, const NeighbourList& nl,
                           std::span<const std::uint8_t> want,
                           std::span<const std::uint8_t> near_surface, double re, double n0,
                           double l0, double alpha, double max_shift, std::span<Vec<D>> out,
                           double re_normal = 0);

}  // namespace scour::fluid
