#pragma once
// fluid.gradient = "min": Koshizuka & Oka (1996), Δφ_ij = φ_j - φ̂_i with φ̂_i the minimum of
// φ over i and its neighbours, which keeps the pair force repulsive.
#include "gradient_pairs.hpp"

namespace scour::fluid::gradients {

struct KoshizukaOka1996 {
  static constexpr bool uses_min = true;
  static double difference(double, double phi_j, double min_i, double) { return phi_j - min_i; }
};

template <int D>
void gradient_koshizuka_oka_1996(const Args<D>& a) { pairs<D, KoshizukaOka1996>(a); }

}  // namespace scour::fluid::gradients
