// A dry granular scene and its driver: grains from lattice boxes and/or a pour
// source, rigid walls (one of which may be a gate removed at a given time), gravity,
// an end time. The app's case loader fills a DryScene; DrySimulation steps it. No I/O.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "scour/core/constants.hpp"
#include "scour/sediment/dem_solver.hpp"

namespace scour::sediment {

struct GrainSpec {
  double diameter = 0.01;      // mean diameter d (m)
  double density = 2650.0;     // ρ_s (kg/m3)
  double polydispersity = 0.15; // diameters uniform in d (1 ± p), p ∈ [0, 0.5)
  std::uint64_t seed = 1;      // random diameters and pour positions
};

// Grains filling the box [lower, upper] on a lattice of spacing a = d_max (1 + gap),
// without overlaps: in 2D a hexagonal lattice (every other row shifted by a/2), in 3D
// a cubic one; each grain is displaced by a random offset of up to ±jitter·a/2 per
// axis (jitter ≤ gap / (1 + gap) keeps them apart) so columns of grains do not stand
// as perfect stacks. They settle under gravity once released.
template <int D>
struct LatticeBox {
  Vec<D> lower = Vec<D>::Zero();
  Vec<D> upper = Vec<D>::Zero();
  double gap = 0.1;     // extra lattice spacing, fraction of d_max
  double jitter = 0.05; // random offset amplitude, fraction of the spacing
};

// Grains dropped one at a time at a uniform random position in a horizontal slot of
// the given width centred on `centre`, falling at `speed`.
template <int D>
struct PourSource {
  Vec<D> centre = Vec<D>::Zero();  // slot centre; its height is the release height
  double width = 0.05;             // m
  double rate = 200.0;             // grains per second
  std::size_t count = 1000;        // grains to pour
  double speed = 0.5;              // m/s downward at release
  // If > 0, the release height follows the heap: max(centre height, top + this), where
  // top is the highest grain moving slower than 0.1 m/s.
  double above_heap = 0.0;
};

template <int D>
struct DryScene {
  GrainSpec grains;
  ContactParams contact;
  SleepParams sleep;
  NeighbourParams neighbours;
  Vec<D> gravity = -core::kGravity * Vec<D>::Unit(kUp<D>);
  std::vector<Wall<D>> walls;
  std::vector<LatticeBox<D>> boxes;
  std::optional<PourSource<D>> pour;
  // Fixed grains (a rough base, bed particles): positions and diameters.
  std::vector<Vec<D>> fixed_positions;
  std::vector<double> fixed_diameters;
  std::optional<std::size_t> gate;  // index into walls: removed at gate_time
  double gate_time = 0.0;           // s
  double end_time = 1.0;            // s
  // If > 0, contact.stiffness (linear law) is replaced by the softened stiffness for
  // which a head-on impact of the heaviest grain on a wall at contact.impact_velocity
  // overlaps by this fraction of the mean diameter (stiffness_for_overlap); 0 keeps it.
  double max_overlap = 0.05;
  void validate() const;  // throws std::invalid_argument naming the bad key
};

template <int D>
class DrySimulation {
 public:
  explicit DrySimulation(const DryScene<D>& scene);

  // One DEM step (and any pour insertion / gate removal due). Returns false once
  // time() ≥ end_time.
  bool step();
  void run_until(double t);
  void run() { run_until(scene_.end_time); }

  double time() const { return solver_.time(); }
  bool finished() const { return solver_.time() >= scene_.end_time; }
  std::size_t poured() const { return poured_; }
  const Grains<D>& grains() const { return solver_.grains(); }
  DemSolver<D>& solver() { return solver_; }
  const DemSolver<D>& solver() const { return solver_; }
  const DryScene<D>& scene() const { return scene_; }

 private:
  double draw_diameter();
  void pour();

  DryScene<D> scene_;
  std::mt19937_64 rng_;
  DemSolver<D> solver_;
  std::size_t poured_ = 0;
  double next_pour_ = 0.0;
  bool gate_open_ = false;
};

extern template struct DryScene<2>;
extern template struct DryScene<3>;
extern template class DrySimulation<2>;
extern template class DrySimulation<3>;

}  // namespace scour::sediment
