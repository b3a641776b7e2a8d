#pragma once
// The Laplacian models of fluid.laplacian, used by the viscous term (laplacian in
// operators.cpp) and the pressure matrix (assemble_ppe): each is the kernel of the pair sum
// and the normalisation that makes the sum exact on the initial lattice. A new model: its
// functions here and its line in kLaplacianModels (and its value in Laplacian and
// kLaplacianNames, scheme.hpp).
#include "scour/fluid/scheme.hpp"

#include <array>
#include <stdexcept>

namespace scour::fluid {

struct LaplacianModel {
  Laplacian form;
  bool hl_kernel;  // the HL kernel (hl_weight, kernel.hpp) instead of w of eq. (4)
  // The coefficient of Σ_j (φ_j - φ_i) kernel_ij, from the lattice values at r_e: λ and n0
  // of eq. (3), Σ r² w_HL of the HL kernel.
  double (*coefficient)(int dimension, double lambda, double n0, double sum_r2w_hl);
};

// Eq. (3) (Koshizuka & Oka 1996): 2 D / (λ n0).
inline double laplacian_koshizuka_oka_1996(int dimension, double lambda, double n0, double) {
  return 2.0 * dimension / (lambda * n0);
}
// The higher-order Laplacian HL (Khayyer & Gotoh 2010), normalised on the lattice: 2 D / Σ r² w_HL.
inline double laplacian_khayyer_gotoh_2010(int dimension, double, double, double sum_r2w_hl) {
  return 2.0 * dimension / sum_r2w_hl;
}

inline constexpr std::array kLaplacianModels{
    LaplacianModel{Laplacian::Standard, false, laplacian_koshizuka_oka_1996},
    LaplacianModel{Laplacian::HigherOrder, true, laplacian_khayyer_gotoh_2010},
};

inline const LaplacianModel& laplacian_model(Laplacian form) {
  for (const auto& m : kLaplacianModels)
    if (m.form == form) return m;
  throw std::logic_error("no Laplacian model registered for this fluid.laplacian");
}

}  // namespace scour::fluid
