#pragma once
// fluid.source = "mixed": the velocity divergence -(ρ/Δt) ∇·u* beside the PND term with a
// small γ (Tanaka & Masunaga 2010). ∇·u* is the divergence model of operators.hpp; a row
// without a source of its own gets none.
#include "source_args.hpp"

namespace scour::fluid::sources {

template <int D>
void source_tanaka_masunaga_2010(const Args<D>& a, Terms& t, PpeInput&, std::span<const double>& div) {
  const std::size_t n = a.x.size();
  t.divergence.resize(n);
  divergence<D>(a.x, a.nl, a.u, a.has_p, a.re, a.n0, a.l0, t.divergence);
  if (!a.sourceless.empty())
    for (std::size_t i = 0; i < n; ++i)
      if (a.sourceless[i]) t.divergence[i] = 0.0;
  div = t.divergence;
}

}  // namespace scour::fluid::sources
