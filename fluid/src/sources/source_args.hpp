#pragma once
// What every source variant of the pressure Poisson equation (fluid.source) reads, and where
// it writes. A variant is one file in this folder and one line in registry.hpp; it adds its
// terms to the PPE input of assemble_ppe (ppe.hpp): the PND term γ (ρ/Δt²)(n* - n0)/n0 that
// assemble_ppe always has (its γ the variant may set), a velocity divergence, or a
// per-particle source of its own.
#include "scour/fluid/operators.hpp"
#include "scour/fluid/ppe.hpp"

#include <span>
#include <vector>

namespace scour::fluid::sources {

template <int D>
struct Args {
  std::span<const Vec<D>> x, u;  // predicted positions and velocities
  const NeighbourList& nl;       // a list holding every pair within re
  std::span<const double> pnd;   // n* at x
  std::span<const double> density;
  std::span<const std::uint8_t> has_p;
  // Rows without a source of their own (1): DEM grains and pore water (FluidSolver); empty: none.
  std::span<const std::uint8_t> sourceless;
  double re, n0, l0, dt;
};

using Terms = SourceTerms;

// Adds the variant's terms to `in` (and, for a divergence term, points `divergence` at it).
template <int D>
using Function = void (*)(const Args<D>&, Terms&, PpeInput& in, std::span<const double>& divergence);

}  // namespace scour::fluid::sources
