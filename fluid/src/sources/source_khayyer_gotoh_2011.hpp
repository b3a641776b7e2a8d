#pragma once
// fluid.source = "hs-ecs": the higher-order source HS (Khayyer & Gotoh 2009),
// (ρ/(n0 Δt)) Dn*/Dt, with the error-compensating terms ECS (Khayyer & Gotoh 2011),
// α1 (ρ/(n0 Δt)) Dn/Dt + α2 (ρ/Δt²)(n - n0)/n0 with α1 = |(n - n0)/n0| and
// α2 = |Δt (Dn/Dt)/n0|. n and Dn/Dt of the ECS terms are evaluated at the predicted state
// (n*, u*) like HS. The whole source is the per-particle term; the PND term is off (γ = 0).
#include "source_args.hpp"

#include <cmath>

namespace scour::fluid::sources {

template <int D>
void source_khayyer_gotoh_2011(const Args<D>& a, Terms& t, PpeInput& in, std::span<const double>&) {
  const std::size_t n = a.x.size();
  t.rate.resize(n);
  t.extra.resize(n);
  pnd_rate<D>(a.x, a.nl, a.u, a.has_p, a.re, a.l0, t.rate);
  const double n0 = a.n0, dt = a.dt;
  for (std::size_t i = 0; i < n; ++i) {
    const double err = (a.pnd[i] - n0) / n0;
    const double a1 = std::abs(err), a2 = std::abs(dt * t.rate[i] / n0);
    t.extra[i] = a.density[i] / (n0 * dt) * (1.0 + a1) * t.rate[i] + a2 * a.density[i] / (dt * dt) * err;
    if (!a.sourceless.empty() && a.sourceless[i]) t.extra[i] = 0.0;
  }
  in.relaxation = 0.0;
  in.extra_source = t.extra;
}

}  // namespace scour::fluid::sources
