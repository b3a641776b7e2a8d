// The two dry validation scenes as ready DryScene values, with the parameters the
// validation tests, the sweep and cases/granular_pile.toml / column_collapse.toml
// share (docs/dem.md §7). Sand-like grains: d = 0.01 m ± 15 %, ρ_s = 2650 kg/m3,
// e = 0.5, μ = 0.5, rolling resistance μ_r (EPSD).
#pragma once

#include "scour/sediment/dry_scene.hpp"

namespace scour::sediment {

// The defaults are the scene's and the contact law's (the case keys' defaults).
struct SandOptions {
  double diameter = GrainSpec{}.diameter;
  double density = GrainSpec{}.density;
  double polydispersity = GrainSpec{}.polydispersity;
  double restitution = ContactParams{}.restitution;
  double friction = ContactParams{}.friction;
  double rolling_friction = ContactParams{}.rolling_friction;  // calibrated: docs/dem.md §7.1
  double max_overlap = DryScene<2>{}.max_overlap;  // softened stiffness: 5 % of d at 1 m/s (docs/dem.md §4)
  double impact_velocity = ContactParams{}.impact_velocity;  // m/s
  std::uint64_t seed = GrainSpec{}.seed;
};

// Grains poured from a slot 5 d wide that rises with the heap (released 1 d above the
// highest resting grain at 0.1 m/s) onto a rigid floor y = 0; `count` grains at up to
// 200 per second; the scene ends `settle` seconds after the last grain is expected.
DryScene<2> granular_pile_scene(const SandOptions& sand, std::size_t count = 800,
                                double settle = 1.5);

// A column `width` wide filled to `fill_height` against the left wall x = 0, behind a
// gate at x = width removed at t = gate_time (the column settles first). With
// rough_base, the floor is a row of touching fixed grains of diameter d centred on
// y = 0 out to x = base_length (a rough bottom as in the experiments of Lajeunesse et
// al. 2005); heights are then measured from y = d/2, the top of that row.
DryScene<2> column_collapse_scene(const SandOptions& sand, double width = 0.2,
                                  double fill_height = 0.3, double gate_time = 0.6,
                                  double end_time = 4.0, bool rough_base = true,
                                  double base_length = 1.0);

}  // namespace scour::sediment
