#pragma once
// The case keys of ContactParams and DryScene (contact_params.hpp, dry_scene.hpp).
// Each is a core::Param: the dotted case key, its unit and its range. The params structs'
// validate() check against these, and scene's key table (scene/src/keys.cpp) states them
// from here, so the reader, `scour keys` and validate() read one range.
#include "scour/core/param.hpp"

namespace scour::sediment::key {

inline constexpr core::Param grains_diameter{"grains.diameter", "m", core::open_closed(0, 1)};
inline constexpr core::Param grains_density{"grains.density", "kg/m3", core::above(0)};
inline constexpr core::Param grains_polydispersity{"grains.polydispersity", "-", core::closed_open(0, 0.5)};
inline constexpr core::Param contact_restitution{"contact.restitution", "-", core::open_closed(0, 1)};
inline constexpr core::Param contact_friction{"contact.friction", "-", core::closed(0, 10)};
inline constexpr core::Param contact_rolling_friction{"contact.rolling_friction", "-", core::closed(0, 10)};
inline constexpr core::Param contact_rolling_damping{"contact.rolling_damping", "-", core::closed(0, 1)};
inline constexpr core::Param contact_stiffness_ratio{"contact.stiffness_ratio", "-", core::open_closed(0, 1)};
inline constexpr core::Param contact_dt_fraction{"contact.dt_fraction", "-", core::closed(5, 1e5)};
inline constexpr core::Param contact_max_overlap{"contact.max_overlap", "-", core::open(0, 0.5)};
inline constexpr core::Param contact_impact_velocity{"contact.impact_velocity", "m/s", core::open_closed(0, 1e3)};
inline constexpr core::Param grain_box_gap{"grain_box[].gap", "-", core::closed(0, 1)};
inline constexpr core::Param grain_box_jitter{"grain_box[].jitter", "-", core::closed(0, 0.5)};
inline constexpr core::Param pour_width{"pour.width", "m", core::above(0)};
inline constexpr core::Param pour_rate{"pour.rate", "1/s", core::above(0)};
inline constexpr core::Param pour_speed{"pour.speed", "m/s", core::at_least(0)};

}  // namespace scour::sediment::key
