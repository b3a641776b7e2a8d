#pragma once
// The fluid options as data (DESIGN.md "Scheme"): every member is switchable from the
// case file by a string key; presets fill them, single keys override a preset.
#include "scour/core/names.hpp"

#include <array>
#include <string_view>

namespace scour::fluid {

// Pressure gradient, eq. (2). Paper: (p_j - p_i); Min: (p_j - p̂_i) with p̂_i the minimum
// over i and its neighbours (Koshizuka & Oka 1996), which keeps the force repulsive.
// Cmps: ((p_i + p_j) - (p̂_i + p̂_j)), antisymmetric so that pair forces cancel and momentum
// is conserved (Khayyer & Gotoh 2008, corrected MPS).
enum class Gradient { Paper, Min, Cmps };
// Laplacian, eq. (3): Standard (weight w), or HigherOrder HL (Khayyer & Gotoh 2010, kernel
// ∇²w; see hl_weight in kernel.hpp). Used by the PPE matrix and the viscous term.
enum class Laplacian { Standard, HigherOrder };
// Source term of the pressure Poisson equation. Pnd: γ(ρ/Δt²)(n* - n0)/n0 (the paper);
// Mixed: -(ρ/Δt)∇·u* + γ(ρ/Δt²)(n* - n0)/n0 with a small γ (Tanaka & Masunaga 2010; equation number not checked here).
// HsEcs: the higher-order source HS, -(ρ/(n0 Δt)) Dn*/Dt (Khayyer & Gotoh 2009), plus the
// error-compensating terms ECS (Khayyer & Gotoh 2011) with their dynamic coefficients
// α1 = |(n - n0)/n0| and α2 = |Δt (Dn/Dt)/n0| (see FluidSolver::step).
enum class Source { Pnd, Mixed, HsEcs };
// Free-surface detection: PND (n* < β n0, the paper), neighbour count (N < β_N N0), or both
// tests must flag a particle (fewer interior particles wrongly set to p = 0 once the lattice
// has become disordered).
enum class SurfaceDetection { Pnd, Count, PndAndCount };
// Particle shifting after the pressure correction: None (the paper) or Fickian (position
// diffusion down the particle-concentration gradient, tangential at the free surface; see
// shifting_displacement in operators.hpp). Velocities are not altered.
enum class Shifting { None, Fickian };
// The pressure a free-surface particle is held at (the Dirichlet value of the PPE). Zero: p = 0
// at the particle's centre (the paper). The surface lies about half a spacing beyond the centre
// along the outward normal n̂, and p = 0 belongs there: with Zero, still water reads ρg l0/2 low
// at every depth (1 % of ρgh in a 0.5 m tank at l0 = 10 mm). Hydrostatic: the weight of that
// half spacing of water, p = ρ max(0, -g·n̂) l0/2, right where the water rests and wrong where it
// accelerates (a falling sheet holds ρg l0/2 instead of 0). Extrapolated: p = max(0, b l0/2)
// with b the slope of the last step's pressure along -n̂ among the particle's neighbours: the
// pressure half a spacing deep on a line of that slope that vanishes at the surface; ρg l0/2 in
// still water, 0 in free fall (surface_pressure and surface_pressure_extrapolated in operators.hpp).
enum class SurfacePressure { Zero, Hydrostatic, Extrapolated };

// Turbulence closure of the viscous term: None (molecular ν only, the paper) or Sps, the
// sub-particle-scale model of Gotoh, Shibahara & Sakai (2001): a Smagorinsky eddy viscosity
// ν_t = (C_s Δ)² |S| from the particle strain rate (smagorinsky_viscosity, operators.hpp).
enum class Turbulence { None, Sps };
// How the SPS stress enters the momentum equation. Laplacian: ∇·((ν + ν_t) ∇u) in the pair
// form of viscous_term (momentum-conserving). Stress: that plus ∇·(ν_t (∇u)ᵀ), so that the
// whole deviatoric stress 2 ν_t S is differentiated (add_transpose_stress).
enum class SpsForm { Laplacian, Stress };

// The case file's words for them (fluid.gradient, .laplacian, .source, .surface_detection,
// .shifting): core/names.hpp.
inline constexpr std::array kGradientNames{core::Named{Gradient::Paper, "paper"}, core::Named{Gradient::Min, "min"},
                                           core::Named{Gradient::Cmps, "cmps"}};
inline constexpr std::array kLaplacianNames{core::Named{Laplacian::Standard, "standard"},
                                            core::Named{Laplacian::HigherOrder, "hl"}};
inline constexpr std::array kSourceNames{core::Named{Source::Pnd, "pnd"}, core::Named{Source::Mixed, "mixed"},
                                         core::Named{Source::HsEcs, "hs-ecs"}};
inline constexpr std::array kSurfaceDetectionNames{core::Named{SurfaceDetection::Pnd, "pnd"},
                                                   core::Named{SurfaceDetection::Count, "count"},
                                                   core::Named{SurfaceDetection::PndAndCount, "pnd+count"}};
inline constexpr std::array kShiftingNames{core::Named{Shifting::None, "none"}, core::Named{Shifting::Fickian, "fickian"}};
inline constexpr std::array kSurfacePressureNames{core::Named{SurfacePressure::Zero, "zero"},
                                                 core::Named{SurfacePressure::Hydrostatic, "hydrostatic"},
                                                 core::Named{SurfacePressure::Extrapolated, "extrapolated"}};
inline constexpr std::array kTurbulenceNames{core::Named{Turbulence::None, "none"}, core::Named{Turbulence::Sps, "sps"}};
inline constexpr std::array kSpsFormNames{core::Named{SpsForm::Laplacian, "laplacian"}, core::Named{SpsForm::Stress, "stress"}};

struct Scheme {
  Gradient gradient = Gradient::Min;
  Laplacian laplacian = Laplacian::Standard;
  Source source = Source::Pnd;
  SurfaceDetection surface = SurfaceDetection::Pnd;
  SurfacePressure surface_pressure = SurfacePressure::Zero;
  bool collision = true;              // Koshizuka-type pairwise collision model
  double collision_distance = 0.85;   // × l0: pairs closer than this that approach collide
  double collision_restitution = 0.2; // restitution of the collision model
  bool clamp_negative_pressure = true;
  // Relaxation γ of the PND source, (γ ρ/Δt²)(n* - n0)/n0: γ = 1 is the bare eq.; standard
  // MPS practice (Koshizuka's textbook code) damps the PND oscillation with γ ≈ 0.2.
  double source_relaxation = 0.2;
  // Artificial compressibility α (1/Pa) of Ikeda et al. (2001): adds (ρ α/Δt²) p_i to the
  // diagonal, which also keeps the matrix definite.
  double compressibility = 0.45e-9;
  bool gradient_correction = false;   // GC, Khayyer & Gotoh 2011 (see operators.hpp gradient)
  // Work limiter of GC: the correction (corrected minus uncorrected gradient) is not
  // antisymmetric and can do work that no pair force balances; on a collapsing column it pumps
  // 1.5 % of the mechanical energy into the water. With the limiter, the part of a particle's
  // correction that would do positive work on it (along its velocity at the start of the step)
  // is removed, so the correction can turn and shorten a particle's pressure force but never
  // feed it energy (FluidSolver::correct; docs/theory.md).
  bool gradient_correction_limiter = false;
  // Dynamic stabilisation DS (after Tsuruta, Khayyer & Gotoh 2013): pairs closer than
  // ds_distance l0 get equal and opposite velocity corrections (mass-weighted, so momentum is
  // conserved) that would restore that distance in ds_relaxation⁻¹ steps. An alternative to the
  // collision model: it also acts on pairs that are close but not approaching.
  bool dynamic_stabilisation = false;
  double ds_distance = 0.9;
  double ds_relaxation = 0.5;
  Shifting shifting = Shifting::None;
  double shifting_coefficient = 0.01;  // α in δr = -α l0² ∇C (per step)
  double shifting_max = 0.1;           // × l0: cap on the shift per step
  Turbulence turbulence = Turbulence::None;
  double smagorinsky = 0.12;           // C_s of the SPS eddy viscosity
  double sps_length = 1.0;             // × l0: the mixing length Δ of the SPS eddy viscosity
  SpsForm sps_form = SpsForm::Laplacian;
};

// Preset "paper": what the reference paper did as far as it says (PAPER.md §2), with the
// customary p̂ gradient and the collision model that standard MPS needs to stay stable.
inline Scheme paper_scheme() { return Scheme{}; }

// Preset "accurate": the combination chosen from the scheme benchmark (docs/performance.md,
// bench/scheme_bench.py; docs/validation.md, "Fluid schemes compared"): p̂ gradient with
// gradient correction and its work limiter, Fickian shifting, PND source with γ = 0.1,
// the extrapolated surface pressure, collision model kept.
inline Scheme accurate_scheme() {
  Scheme s;
  s.surface_pressure = SurfacePressure::Extrapolated;
  s.gradient_correction = true;
  s.gradient_correction_limiter = true;
  s.shifting = Shifting::Fickian;
  s.source_relaxation = 0.1;
  return s;
}

// The presets by name (fluid.scheme).
using SchemePreset = Scheme (*)();
inline constexpr std::array kSchemePresetNames{core::Named<SchemePreset>{paper_scheme, "paper"},
                                               core::Named<SchemePreset>{accurate_scheme, "accurate"}};

}  // namespace scour::fluid
