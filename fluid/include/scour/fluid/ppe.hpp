#pragma once
// Assembly of the pressure Poisson equation (PAPER.md §2, semi-implicit step):
//   <∇²p>_i = -(ρ_i/Δt²) (n*_i - n0)/n0,
// with free-surface particles as Dirichlet p = 0 eliminated from the unknowns, so the
// matrix is A = -(discrete Laplacian): symmetric, and positive definite wherever every
// cluster of unknowns touches a Dirichlet particle. Clusters that touch none (a pocket
// sealed by walls) are made definite by pinning one particle to p = 0: eq. (2) uses only
// pressure differences, so the pin shifts that cluster's pressure without changing forces.
#include "scour/fluid/neighbour_grid.hpp"
#include "scour/fluid/scheme.hpp"

#include <Eigen/Sparse>

#include <span>
#include <vector>

namespace scour::fluid {

// Row-major: Eigen multiplies row-major sparse matrices in parallel (OpenMP); A is symmetric,
// so its rows are also its columns.
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

struct PpeSystem {
  SparseMatrix A;
  Eigen::VectorXd b;
  Eigen::VectorXd x;             // solution (warm start on entry to the solver)
  std::vector<int> unknown_of;   // particle -> unknown index, -1 if not an unknown
  std::vector<int> particle_of;  // unknown -> particle
  int pinned_clusters = 0;       // isolated clusters pinned in the last assembly

  // Work buffers, kept to avoid allocation from step to step.
  std::vector<int> row_nnz_;
  std::vector<int> row_bound_;  // where each row is written in the scratch arrays (assembly)
  std::vector<int> inner_scratch_;
  std::vector<double> val_scratch_;
  std::vector<int> queue_;  // breadth-first queue of the component pass
  std::vector<std::uint8_t> anchored_;
};

struct PpeInput {
  double re = 0;          // Laplacian radius (m)
  double n0_lap = 0;      // reference PND at re
  double lambda = 0;      // eq. (3) at re
  double n0_source = 0;   // reference PND of the source term (re_pnd)
  double dt = 0;
  double l0 = 0;
  double relaxation = 1.0;      // γ of the source term
  double compressibility = 0;   // α (1/Pa)
  Laplacian laplacian = Laplacian::Standard;  // the matrix's Laplacian model (laplacian_models.hpp)
  double sum_r2w_hl = 0;        // lattice normalisation of HL at re (LatticeReference)
  // Optional per-particle terms added to the right-hand side A p = b (Pa/m², already scaled),
  // e.g. the HS + ECS source; empty: none.
  std::span<const double> extra_source;
  // Optional per-particle pressure of the Dirichlet particles (Pa; Scheme::surface_pressure);
  // empty: p = 0. A Dirichlet neighbour j of row i adds a_ij p_j to b_i.
  std::span<const double> dirichlet_pressure;
};

// The per-particle buffers of the PPE source variants (fluid/src/sources/): Dn*/Dt, a source
// of their own, ∇·u*. Resized, never shrunk.
struct SourceTerms {
  std::vector<double> rate, extra, divergence;
};

// unknown[i] != 0: particle i carries a pressure unknown. dirichlet[i] != 0: its pressure is
// known (p = 0 or in.dirichlet_pressure, free surface). Neither: not in the Laplacian (dummy walls). density[i] and
// pnd_star[i] feed the source term; a non-empty divergence[i] (∇·u*) adds the mixed source. Fills sys.A, sys.b and the index maps.
template <int D>
void assemble_ppe(std::span<const Vec<D>> x, const NeighbourList& nl,
                  std::span<const std::uint8_t> unknown, std::span<const std::uint8_t> dirichlet,
                  std::span<const double> density, std::span<const double> pnd_star,
                  std::span<const double> divergence, const PpeInput& in, PpeSystem& sys);

}  // namespace scour::fluid
