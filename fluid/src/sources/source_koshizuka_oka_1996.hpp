#pragma once
// fluid.source = "pnd": the PND source of MPS (Koshizuka & Oka 1996; the reference paper's
// PPE), <∇²p>_i = -γ (ρ/Δt²)(n*_i - n0)/n0, with γ = fluid.source_relaxation. assemble_ppe
// has this term already: nothing to add.
#include "source_args.hpp"

namespace scour::fluid::sources {

template <int D>
void source_koshizuka_oka_1996(const Args<D>&, Terms&, PpeInput&, std::span<const double>&) {}

}  // namespace scour::fluid::sources
