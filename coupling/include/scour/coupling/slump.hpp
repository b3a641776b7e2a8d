#pragma once
// Slope failure of the movable bed (docs/theory.md "Slopes that slump"): the bed is a rigid
// lattice until a particle is picked, so without this the flanks of a scour hole stand at any
// angle. Every `interval` seconds the top of the sand (bed and resting sediment, read at each
// bed column by a gauge ball of radius kSlumpGauge spacings: sand_surface) is checked column
// by column against the angle of repose φ: sand cannot stand above the cone of slope tan φ
// raised from any column within kSlumpWindow spacings. A column that stands higher than that
// by more than one lattice step allows (slump_slack) loses its highest surface bed particle,
// unless sediment lies on it: the particle is released as a pick releases it, a heavy
// particle in pickup mode, a grain in dem mode, moving towards the low side. How much a
// failing column loses at one check is SlumpRelease.
#include "scour/coupling/erosion.hpp"
#include "scour/core/names.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace scour::coupling {

inline constexpr double kSlumpWindow = 5.0;  // × l0: reach of the repose cones
// × l0: the gauge of the slope check, whatever bed_profile.gauge_radius the probes use. With
// a foot of one spacing a one-layer lattice step reads as two rises, 0.618 and 0.382 spacings,
// so the staircase of a gentle lattice slope is not a row of 45 degree cliffs.
inline constexpr double kSlumpGauge = 1.0;

// What a failing column loses at one check (erosion.slump_release). Wedge (the default):
// every surface particle of a failing column whose top face stands above the column's repose
// cone of the check's reading (by more than the slack), from the top down, at once: the
// failing wedge moves as one. Top (the rule before it): its highest surface bed particle, one
// per column per check. Released one at a time, the top grain of a steep face lands in the
// nest of the step below, covers it from the check, and the face keeps the angle of its
// lattice steps.
enum class SlumpRelease { Top, Wedge };
inline constexpr std::array kSlumpReleaseNames{core::Named{SlumpRelease::Top, "top"},
                                               core::Named{SlumpRelease::Wedge, "wedge"}};

struct SlumpParams {
  bool enabled = true;         // erosion.slump (the paper: false, a bed that never slumps)
  double repose_deg = 32.0;    // erosion.repose_angle: the DEM heap's measured 31.8 deg (docs/dem.md 7.1)
  double interval = 0.05;      // erosion.slump_interval, s: about the time a grain takes to fall
                               // one diameter in water from rest, sqrt(2 d / g'), at d = 10 mm
  // erosion.slump_speed, m/s: a released particle starts towards the low side at this speed
  // (a square-stacked grain is in frictional equilibrium even on a cliff: released at rest,
  // a DEM grain stays and rejoins the bed where it was). About the speed a grain reaches
  // sliding one diameter down the repose slope in water, sqrt(2 g' d sin φ) with
  // g' = g (s − 1)/(s + C_m): 0.23 m/s for d = 10 mm, s = 2.65, C_m = 0.5.
  double speed = 0.2;
  SlumpRelease release = SlumpRelease::Wedge;  // erosion.slump_release
  void validate() const;       // throws std::invalid_argument naming the key
};

// How far column c of the profile z (over the sorted columns x) stands above the lowest cone
// of slope tan_phi raised from the other columns within `window`:
//   e_c = z_c − min_{0 < |x_k − x_c| <= window} (z_k + |x_k − x_c| tan φ)   (< 0: stable).
// No other column in reach: −inf. `downhill` (optional) gets the side of the lowest cone's
// column: −1 (towards −x) or +1.
double slump_excess(std::span<const double> x, std::span<const double> z, std::size_t c, double tan_phi,
                    double window, int* downhill = nullptr);
// The largest excess that does not slump: the larger rise of a one-layer lattice step as the
// gauge reads it (0.618 l0) less l0 tan φ, where that is positive, plus 0.05 l0. The steepest
// straight slope that stands is then tan α = tan φ + slack / (kSlumpWindow l0): 32.4 degrees
// for φ = 32.
double slump_slack(double spacing, double tan_phi);

class SlopeFailure {
 public:
  SlopeFailure() = default;
  SlopeFailure(const SlumpParams& s, double spacing) : s_(s), l0_(spacing) { s_.validate(); }

  // At `time`, if a check is due: releases the surface bed particles that stand above the
  // repose cones on the top of the sand (`sand`: what counts as sand; its gauge radius is not
  // used) and are not covered by sediment, and returns how many; else 0. `list` is a
  // neighbour list of p at its current order (cutoff >= 1.5 spacings). Released particles are
  // counted in rep.picked_slump.
  int apply(fluid::Particles<2>& p, ErosionModel& erosion, const fluid::NeighbourList& list,
            const SandSurfaceParams& sand, double time, ErosionReport& rep);

  long total() const { return total_; }
  const SlumpParams& params() const { return s_; }

  struct State {
    double next = 0;  // time of the next check
    long total = 0;
  };
  State state() const { return {next_, total_}; }
  void set_state(const State& s) { next_ = s.next, total_ = s.total; }

 private:
  SlumpParams s_;
  double l0_ = 0;
  double next_ = 0;
  long total_ = 0;
  // The slot of the highest surface bed particle of every column (-1: none).
  void find_tops(const fluid::Particles<2>& p, const MovableBed& bed);

  std::vector<int> top_;     // per column: the slot of its highest surface bed particle, -1 none
  std::vector<double> z_;    // per column: the top of the sand
  // Per column, at the check's reading: the lowest repose cone over it, the side of the column
  // that cone rises from (-1, +1), and whether the column stands above it by more than the slack.
  std::vector<double> cone_;
  std::vector<int> side_;
  std::vector<char> fails_;
  std::vector<std::int64_t> released_;  // ids released at this check
};

}  // namespace scour::coupling
