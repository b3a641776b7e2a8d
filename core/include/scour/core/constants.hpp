#pragma once
// Physical constants, each written once.

namespace scour::core {

// Standard gravity (m/s²): the default gravity of every case and of the DEM's dry scenes.
inline constexpr double kGravity = 9.81;

}  // namespace scour::core
