#pragma once
// fluid.gradient = "paper": eq. (2) of the reference paper (Gotoh et al., PAPER.md §2), the
// MPS gradient with the particle's own pressure, Δφ_ij = φ_j - φ_i.
#include "gradient_pairs.hpp"

namespace scour::fluid::gradients {

struct PaperEq2 {
  static constexpr bool uses_min = false;
  static double difference(double phi_i, double phi_j, double, double) { return phi_j - phi_i; }
};

template <int D>
void gradient_paper_eq2(const Args<D>& a) { pairs<D, PaperEq2>(a); }

}  // namespace scour::fluid::gradients
