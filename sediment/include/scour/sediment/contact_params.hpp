// Contact-law parameters, their validation, and the closed-form relations between
// them (damping from restitution, contact duration, stiffness from a target overlap).
// docs/dem.md §2 maps each formula here to its equation.
#pragma once

#include "scour/core/names.hpp"

#include <array>

namespace scour::sediment {

enum class NormalLaw {
  linear,  // linear spring–dashpot, damping from e exactly (docs/dem.md eq. 2.2)
  hertz,   // Hertz spring with Tsuji's δ^1/4 dashpot, Mindlin tangential stiffness
};

enum class RollingLaw {
  none,
  epsd,  // elastic–plastic spring–dashpot, Ai, Chen, Rotter & Ooi (2011) model C
};

inline constexpr std::array kNormalLawNames{core::Named{NormalLaw::linear, "linear"},
                                            core::Named{NormalLaw::hertz, "hertz"}};
inline constexpr std::array kRollingLawNames{core::Named{RollingLaw::none, "none"}, core::Named{RollingLaw::epsd, "epsd"}};

struct ContactParams {
  NormalLaw normal = NormalLaw::linear;
  double stiffness = 1.0e4;         // k_n (N/m), linear law
  double youngs_modulus = 5.0e6;    // E (Pa), Hertz law (a softened value is the norm)
  double poisson_ratio = 0.3;       // ν, Hertz–Mindlin
  double restitution = 0.5;         // e ∈ (0, 1], normal coefficient of restitution
  double stiffness_ratio = 2.0 / 7.0;  // k_t / k_n ∈ (0, 1], linear law
  double friction = 0.5;            // μ ≥ 0, Coulomb sliding friction
  RollingLaw rolling = RollingLaw::epsd;
  double rolling_friction = 0.5;    // μ_r ≥ 0, limit torque μ_r R* |F_n| (calibrated: docs/dem.md §7.1)
  double rolling_damping = 0.3;     // η_r ∈ [0, 1], fraction of critical rolling damping
  double dt_fraction = 50.0;        // dt = t_c / dt_fraction, ∈ [5, 1e5]
  double impact_velocity = 1.0;     // m/s > 0, sets t_c of the (rate-dependent) Hertz law

  // Throws std::invalid_argument with a one-line message naming the parameter, its
  // value and the allowed range.
  void validate() const;
};

// Damping ratio ζ = c / (2 sqrt(m k)) of the linear spring–dashpot that gives
// restitution e: ζ = -ln e / sqrt(π² + ln² e).
double damping_ratio(double restitution);

// Dashpot coefficient c (N s/m) of the linear law for effective mass m and stiffness k.
double linear_damping(double stiffness, double mass_eff, double restitution);

// Duration of a linear spring–dashpot collision: t_c = sqrt(π² + ln² e) sqrt(m/k).
double linear_contact_duration(double stiffness, double mass_eff, double restitution);

// Duration of an undamped Hertz collision at impact velocity v:
// t_c = 2.9432 δ_max / v with δ_max = (15 m v² / (16 E* sqrt(R*)))^(2/5).
double hertz_contact_duration(double modulus_eff, double radius_eff, double mass_eff,
                              double velocity);

// Effective moduli of two grains of the same material: E* = E / (2 (1 - ν²)),
// G* = E / (4 (2 - ν)(1 + ν)). For a grain against a rigid wall of the same material
// the same values are used (documented choice).
double effective_youngs_modulus(double youngs_modulus, double poisson_ratio);
double effective_shear_modulus(double youngs_modulus, double poisson_ratio);

// Softened stiffness: the linear k for which an undamped head-on impact at velocity v
// compresses by at most `overlap` (½ m v² = ½ k δ²): k = m v² / δ².
double stiffness_for_overlap(double mass_eff, double velocity, double overlap);

// Reduced quantities.
inline double reduced(double a, double b) { return a * b / (a + b); }

}  // namespace scour::sediment
