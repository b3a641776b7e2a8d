#pragma once
// fluid.gradient = "cmps": the corrected MPS of Khayyer & Gotoh (2008),
// Δφ_ij = (φ_i + φ_j) - (φ̂_i + φ̂_j): antisymmetric, so pair forces cancel and momentum is
// conserved.
#include "gradient_pairs.hpp"

namespace scour::fluid::gradients {

struct KhayyerGotoh2008 {
  static constexpr bool uses_min = true;
  static double difference(double phi_i, double phi_j, double min_i, double min_j) {
    return (phi_i + phi_j) - (min_i + min_j);
  }
};

template <int D>
void gradient_khayyer_gotoh_2008(const Args<D>& a) { pairs<D, KhayyerGotoh2008>(a); }

}  // namespace scour::fluid::gradients
