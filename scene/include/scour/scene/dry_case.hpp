#pragma once
// Dry granular cases (no water): grains, contact law, grain boxes or a pour, walls as DEM
// segments. They run on the DEM module alone (scour::sediment), with no pressure solve.
#include "scour/core/names.hpp"
#include "scour/sediment/dry_scene.hpp"

#include <array>
#include <string>
#include <vector>

namespace scour::scene {

enum class GrainProbeType { ReposeAngle, Front, Height, Moving };
inline constexpr std::array kGrainProbeTypeNames{
    core::Named{GrainProbeType::ReposeAngle, "repose_angle"}, core::Named{GrainProbeType::Front, "front"},
    core::Named{GrainProbeType::Height, "height"}, core::Named{GrainProbeType::Moving, "moving"}};  // grain_probe[].type

struct GrainProbe {
  std::string name;
  GrainProbeType type = GrainProbeType::Front;
  double origin = 0;  // front: x of the reference wall; height, repose_angle: floor level
  double max_gap = 0; // front: ignore grains beyond a gap wider than this (0: none)
};

struct DryCase {
  sediment::DryScene<2> scene;  // end_time includes the settling time
  double settle = 0;            // s simulated before t = 0 (not written)
  std::vector<GrainProbe> probes;
};

}  // namespace scour::scene
