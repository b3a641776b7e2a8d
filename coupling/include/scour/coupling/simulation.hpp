#pragma once
// The coupled time loop (DESIGN.md "One coupled step"): the fluid step, then erosion
// (pick-up) on the movable bed; the phases a scene does not need are listed by skipped().
#include "scour/coupling/boundaries.hpp"
#include "scour/coupling/erosion.hpp"
#include "scour/coupling/grain_phase.hpp"
#include "scour/coupling/probes.hpp"
#include "scour/fluid/fluid_solver.hpp"
#include "scour/fluid/operators.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace scour::coupling {

// What becomes of a picked bed particle (DESIGN.md "SedimentMode"): pickup = a heavy MPS
// particle that never rejoins the bed (the paper); dem = a DEM grain carried by the flow
// that may settle and rejoin the bed (docs/coupling.md). 2D only.
enum class SedimentMode { Pickup, Dem };
inline constexpr std::array kSedimentModeNames{core::Named{SedimentMode::Pickup, "pickup"},
                                              core::Named{SedimentMode::Dem, "dem"}};  // sediment.mode

struct SimulationConfig {
  fluid::FluidParams fluid;
  std::vector<ProbeSpec> probes;
  int reorder_interval = 25;  // steps between sorts of the particle store (FluidSolver::store_order)
  bool erosion_enabled = true;  // false: the movable bed stays put (a fixed bed, still measured)
  // s: the pick-up rules neither sample nor fire before this time (the start-up transient of
  // water released at rest on a lattice is not flow; erosion.start_time)
  double erosion_start = 0.0;
  ErosionParams erosion;
  SedimentMode sediment_mode = SedimentMode::Pickup;
  GrainParams grains;  // dem mode only
  std::vector<Vec2> reference_bed;  // polyline for scour_depth; empty: the initial bed
  std::vector<InflowSpec> inflows;  // 2D only
  std::vector<OutflowSpec> outflows;  // 2D only
  double time_end = 0;  // s; > 0: storage for every particle the inflows will add is reserved
};

struct Counts {
  std::size_t water = 0, sediment = 0, bed = 0, wall = 0, dummy = 0;
};

template <int D>
class Simulation {
 public:
  Simulation(const SimulationConfig& cfg, fluid::Particles<D> initial);

  // One coupled step with the adaptive time step, clipped so as not to pass t_stop. On a
  // StabilityError the state is rolled back to before the step and the error rethrown.
  fluid::StepReport step(double t_stop);

  double time() const { return time_; }
  long steps() const { return steps_; }
  // Moving particles removed since the start (left the domain or an outflow), and of them
  // the sediment particles and those taken by an outflow; particles added by inflows.
  std::size_t removed() const { return removed_; }
  std::size_t removed_sediment() const { return removed_sediment_; }
  std::size_t outflow_removed() const { return outflow_removed_; }
  std::size_t generated() const { return generated_; }
  bool has_inflow() const { return !inflow_.empty(); }
  bool has_outflow() const { return !cfg_.outflows.empty(); }
  // Prescribed level of the first outflow at the current time (m); 0 without one.
  double outflow_level() const;
  // Wall seconds spent in erosion and in the open boundaries plus removal, since the start.
  double erosion_seconds() const { return erosion_seconds_; }
  double boundary_seconds() const { return boundary_seconds_; }
  double dem_seconds() const { return dem_seconds_; }  // grain phase (dem mode): forces, sub-steps, resettlement
  fluid::DtLimit last_dt_limit() const { return last_limit_; }
  const fluid::Particles<D>& particles() const { return p_; }
  const fluid::FluidSolver<D>& fluid() const { return fluid_; }
  Counts counts() const;

  const std::vector<ProbeSpec>& probes() const { return cfg_.probes; }
  void probe_values(std::vector<double>& out) const;
  std::vector<std::string> skipped() const;
  void add_inactive(std::vector<std::string>& s) const;

  // The movable bed (2D cases with flag::movable_bed particles); null without one.
  const ErosionModel* erosion() const { return erosion_.get(); }
  // Bed profile z_b at the column x of erosion()->bed(), current after every step.
  std::span<const double> bed_z() const { return z_bed_; }
  std::span<const double> bed_reference() const { return z_ref_; }
  const ErosionReport& last_erosion() const { return last_erosion_; }
  // dem mode: the DEM grain phase (null in pickup mode, which builds no DEM state).
  const GrainPhase* grains() const { return grains_.get(); }
  const GrainReport& last_grains() const { return last_grains_; }
  long total_resettled() const { return total_resettled_; }

  // Restart (checkpoint.h5): everything that evolves, so that a simulation built from the
  // same case and restored continues bit for bit as the one saved (same thread count): the
  // particles (every array, the pressure being the next solve's warm start), time, steps,
  // counters, the fluid's failed-solve count, the cell order of the next reorder, the
  // erosion windows and bed profile and slots, the inflow columns, in dem mode the grain
  // phase (DEM grains, contact histories, resettlement clocks).
  void save(io::Archive& a) const;
  // Throws io::ArchiveError when the checkpoint does not fit this simulation's case.
  void restore(const io::Archive& a);

 private:
  SimulationConfig cfg_;
  fluid::Particles<D> p_, last_good_, scratch_;
  fluid::FluidSolver<D> fluid_;
  std::vector<int> order_;
  std::vector<std::uint8_t> keep_;
  std::unique_ptr<ErosionModel> erosion_;
  std::vector<double> z_bed_, z_ref_;
  ErosionReport last_erosion_;
  std::unique_ptr<GrainPhase> grains_;
  GrainReport last_grains_;
  long total_resettled_ = 0;
  void erode();
  std::size_t removed_ = 0, removed_sediment_ = 0, outflow_removed_ = 0, generated_ = 0;
  std::vector<Inflow> inflow_;
  double erosion_seconds_ = 0, boundary_seconds_ = 0, dem_seconds_ = 0;
  void move_grains(double dt);
  void remove_outside();
  double time_ = 0;
  long steps_ = 0;
  fluid::DtLimit last_limit_ = fluid::DtLimit::Max;
  bool restored_order_ = false;  // order_ holds the saved cell order for the next reorder
};

extern template class Simulation<2>;
extern template class Simulation<3>;

}  // namespace scour::coupling
