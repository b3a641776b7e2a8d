#include "scour/sediment/contact_params.hpp"

#include "scour/sediment/keys.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace scour::sediment {
void ContactParams::validate() const {
  using core::require;
  // Not case keys (the case sets the stiffness from contact.max_overlap): checked here only.
  require(stiffness > 0.0 && std::isfinite(stiffness), "contact.stiffness", stiffness, "> 0 N/m");
  require(youngs_modulus > 0.0 && std::isfinite(youngs_modulus), "contact.youngs_modulus", youngs_modulus, "> 0 Pa");
  require(poisson_ratio > -1.0 && poisson_ratio < 0.5, "contact.poisson_ratio", poisson_ratio, "(-1, 0.5)");
  require(key::contact_restitution, restitution);
  require(key::contact_stiffness_ratio, stiffness_ratio);
  require(key::contact_friction, friction);
  require(key::contact_rolling_friction, rolling_friction);
  require(key::contact_rolling_damping, rolling_damping);
  require(key::contact_dt_fraction, dt_fraction);
  require(key::contact_impact_velocity, impact_velocity);
}

double damping_ratio(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double linear_damping(double k, double m, double e) {
  return 2.0 * damping_ratio(e) * std::sqrt(m * k);
}

double linear_contact_duration(double k, double m, double e) {
  const double l = std::log(e);
  return std::sqrt(std::numbers::pi * std::numbers::pi + l * l) * std::sqrt(m / k);
}

double hertz_contact_duration(double modulus_eff, double radius_eff, double mass_eff,
                              double v) {
  // ∫0^1 dx / sqrt(1 - x^(5/2)) = (2/5) B(2/5, 1/2) = 1.47159...
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  const double delta_max =
      std::pow(15.0 * mass_eff * v * v / (16.0 * modulus_eff * std::sqrt(radius_eff)), 0.4);
  return 2.0 * integral * delta_max / v;
}

double effective_youngs_modulus(double e, double nu) { return e / (2.0 * (1.0 - nu * nu)); }

double effective_shear_modulus(double e, double nu) {
  return e / (4.0 * (2.0 - nu) * (1.0 + nu));
}

double stiffness_for_overlap(double m, double v, double overlap) {
  if (!(overlap > 0.0)) {
    throw std::invalid_argument("target overlap = " + std::to_string(overlap) +
                                " m, expected > 0");
  }
  return m * v * v / (overlap * overlap);
}

}  // namespace scour::sediment
