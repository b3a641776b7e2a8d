#pragma once
// dem mode (docs/coupling.md): the grains that left the bed (or were released) are DEM
// grains. Each lives in two stores under one id: in the fluid store as a driven particle
// (kind Sediment, flag::driven: a moving wall for the PND and the pressure), and in the DEM
// store, which moves it. Per fluid step:
//   fluid quantities at each grain (pressure gradient, fluid velocity and acceleration,
//   voidage) -> DEM sub-steps at the contact time step, the drag updated with the grain's
//   slip each sub-step -> the fluid impulse on each grain given back to its water neighbours
//   (kernel-weighted, exactly opposite) -> pore water trapped under a grain exchanges places
//   with it -> resettlement of grains (and resting clusters) at rest on the bed.
// The DEM store holds the moving grains and, as fixed grains, only the wall and bed
// particles within reach of one: its work scales with the moving grains, not with the bed.
#include "scour/core/constants.hpp"
#include "scour/core/names.hpp"
#include "scour/coupling/erosion.hpp"
#include "scour/fluid/particles.hpp"
#include "scour/sediment/dem_solver.hpp"

#include <array>
#include <string>
#include <vector>

namespace scour::coupling {

// Where the pressure gradient of the force −V∇p comes from (docs/coupling.md §2).
enum class PressureGradient {
  Flow,   // the undisturbed flow's: −∇p = ρ (Du_f/Dt − g), Du_f/Dt the kernel mean of the water accelerations
  Field,  // the solved MPS pressure at the grain (corrected gradient); includes the grain's own displacement pressure
};

// Who gives the water the reaction of the pressure-gradient force F_p (docs/coupling.md §3).
enum class PressureReaction {
  Exchange,  // the exchange returns −F_p with the drag (the grain's cell in the PPE gives it too)
  Field,     // the grain's cell in the pressure equation alone: the exchange returns drag, lift and added mass
  // the grain's cell gives the water the reaction of a cell of water, (l0³/V) F_p; the exchange
  // returns the drag, lift and added mass and takes back the cell's excess, (l0³/V − 1) F_p
  Balanced,
  // as Balanced, but the excess taken back is that of the grain's buoyancy in still water,
  // (l0³/V − 1)(−ρ V g): a constant, where Balanced's follows the instantaneous F_p
  BalancedStill,
};
inline constexpr std::array kPressureReactionNames{core::Named{PressureReaction::Exchange, "exchange"},
                                                   core::Named{PressureReaction::Field, "field"},
                                                   core::Named{PressureReaction::Balanced, "balanced"},
                                                   core::Named{PressureReaction::BalancedStill, "balanced-still"}};  // sediment.pressure_reaction

struct GrainParams {
  double density = 2650.0;       // ρ_s (kg/m³); diameter d = l0
  double added_mass = 0.5;       // C_m of the added mass C_m ρ V (sphere: 0.5)
  double fluid_radius = 3.1;     // × l0: kernel radius of the fluid velocity at a grain and of the reaction
  PressureGradient pressure_gradient = PressureGradient::Flow;
  PressureReaction pressure_reaction = PressureReaction::Balanced;
  double lift = 0.0;             // C_L of the lift across the grain (wiberg_smith_lift); 0 none
  // balanced forms: take back the cell's excess also for the part of a grain's submerged weight
  // that its contacts carry (the earlier versions); false takes back only the free part
  // (GrainPhase::excess_taken_back).
  bool take_back_supported = false;
  double rejoin_distance = 1.0;  // × d: a grain may rejoin the bed once this far from where it left it
  double rejoin_time = 0.0;      // s: ... or once this long a moving grain (0: the distance alone)
  bool resettle = true;          // grains at rest on the bed rejoin it
  double resettle_speed = 0.02;  // m/s: mean speed over resettle_time below this counts as at rest
  double resettle_time = 0.05;   // s at rest (and supported, touching the bed) before rejoining
  double cover_ratio = 0.9;      // a bed surface particle is covered at fixed-particle PND >= ratio n0
  double max_overlap = 0.05;     // softened stiffness: overlap at contact.impact_velocity, × d
  sediment::ContactParams contact{};
  void validate() const;         // throws std::invalid_argument naming the key
};

struct FluidConstants {
  double spacing = 0.01, density = 1000.0, viscosity = 1e-6;
  Eigen::Vector2d gravity{0.0, -core::kGravity};
  double re_pnd = 2.1;  // × l0
};

struct GrainReport {
  int adopted = 0;      // grains that entered the DEM this step
  int resettled = 0;    // grains that rejoined the bed this step
  int covered = 0;      // bed surface particles that became inner ones
  int drained = 0;      // pore-water exchanges: a grain took the place of trapped water below it
  int substeps = 0;     // DEM sub-steps of this fluid step
  Eigen::Vector2d impulse_on_grains = Eigen::Vector2d::Zero();  // Σ fluid impulse on the grains (N s)
  Eigen::Vector2d impulse_on_water = Eigen::Vector2d::Zero();   // Σ m_w Δu given to the water (N s)
  Eigen::Vector2d unmatched = Eigen::Vector2d::Zero();          // impulse of grains without water (not applied)
  Eigen::Vector2d wall_on_water = Eigen::Vector2d::Zero();      // walls and bed on squeezed water (a wall reaction)
  // pressure_reaction = field or balanced: the part of the fluid impulse on the grains that the
  // exchange leaves to the grains' cells in the pressure equation (cell_share() F_p dt; all of
  // F_p for a grain in a pack): impulse_on_grains + pressure_on_grains is the whole impulse
  Eigen::Vector2d pressure_on_grains = Eigen::Vector2d::Zero();
};

// A grain that rejoined the bed: where it left the bed (or was released) and where it rejoined.
struct Rejoin {
  std::int64_t id = 0;
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();
  double moving_time = 0;  // s as a moving grain
};

class GrainPhase {
 public:
  GrainPhase(const GrainParams& g, const FluidConstants& f);

  // Takes every Sediment particle of p that is not yet driven into the DEM (it becomes
  // driven). Called after erosion picked particles, and once at the start.
  int adopt(fluid::Particles<2>& p);

  // One fluid step dt after the fluid solver moved the water: `before` is the store at the
  // start of the step (same order as p, for the fluid acceleration), `list` a neighbour list
  // of p (cutoff >= fluid_radius l0). `erosion` (may be null) receives resettled grains.
  GrainReport step(fluid::Particles<2>& p, const fluid::Particles<2>& before, const fluid::NeighbourList& list,
                   double dt, ErosionModel* erosion);

  // Drops the DEM grains whose particles left the store (removed outside the domain).
  void forget_missing(const fluid::Particles<2>& p);

  std::size_t moving() const;  // mobile DEM grains
  const sediment::DemSolver<2>& dem() const { return dem_; }
  // Fluid quantities at grain k (DEM index) of the last step.
  const Eigen::Vector2d& fluid_velocity(std::size_t k) const { return uf_[k]; }
  const Eigen::Vector2d& pressure_force(std::size_t k) const { return fp_[k]; }
  double voidage(std::size_t k) const { return eps_[k]; }
  const Eigen::Vector2d& lift_force(std::size_t k) const { return fl_[k]; }
  // Every grain that rejoined the bed so far, in order.
  const std::vector<Rejoin>& rejoined() const { return rejoined_; }

  // Restart state: the DEM state with its contact histories, the resettlement clocks and
  // anchors (one per DEM grain) and the previous step's water velocities by id (u_prev is 0
  // where u_prev_set is 0). set_state throws std::invalid_argument when the DEM state does
  // not fit (DemSolver::restore).
  struct State {
    sediment::DemCheckpoint<2> dem;
    std::vector<double> rest_time;
    std::vector<Eigen::Vector2d> rest_anchor;
    std::vector<Eigen::Vector2d> u_prev;
    std::vector<std::uint8_t> u_prev_set;
    double dt_prev = 0;
    // per DEM grain: where it left the bed, the farthest it has been from there (m), its time
    // as a moving grain (s); and the log of rejoined grains
    std::vector<Eigen::Vector2d> pick;
    std::vector<double> pick_far, pick_time;
    std::vector<Rejoin> rejoined;
  };
  State state() const;
  void set_state(State s);

 private:
  static constexpr double kWaterContact = 0.85;  // × l0: grain-water contact distance (the fluid's collision distance)
  // ---- the parts of step(), in order ------------------------------------------------------
  void gather_fixed_partners(const fluid::Particles<2>& p, const fluid::NeighbourList& list);
  void remove_unkept(const fluid::Particles<2>& p);
  void fluid_at_grains(const fluid::Particles<2>& p, const fluid::Particles<2>& before,
                       const fluid::NeighbourList& list);
  void find_squeezed_water(const fluid::Particles<2>& p, const fluid::NeighbourList& list);
  int run_substeps(const fluid::Particles<2>& p, double dt);
  void return_impulses(fluid::Particles<2>& p, const fluid::NeighbourList& list, GrainReport& rep);
  void write_grains(fluid::Particles<2>& p) const;
  // Pore-water drainage (drain.cpp): a grain takes the place of trapped water below it, the water its.
  void drain(fluid::Particles<2>& p, const fluid::NeighbourList& list, GrainReport& rep);
  // Resettlement (resettle.cpp): grains at rest, carried by their contacts, rejoin the bed.
  void resettle(fluid::Particles<2>& p, const fluid::NeighbourList& list, double dt, ErosionModel* erosion,
                GrainReport& rep);
  void remember_water(const fluid::Particles<2>& before, double dt);
  // ---- bookkeeping -------------------------------------------------------------------------
  void index_particles(const fluid::Particles<2>& p);
  void fit_pick_state();  // pick_, pick_far_, pick_time_ sized to the DEM store
  // The share of F_p whose reaction the exchange leaves to the grain's cell in the pressure
  // equation (docs/coupling.md §3): exchange 0 (it returns all of F_p, the cell gives its own
  // on top), field 1, balanced l0³/V (the exchange takes back the cell's excess).
  double cell_share() const;
  // The part of the cell's excess that `balanced` and `balanced-still` take back from grain k's
  // water (docs/coupling.md §3): 1 where water fills at least kFullWaterShare of the grain's
  // kernel, falling in proportion below it.
  double excess_taken_back(std::size_t k) const;
  // The share of grain k's submerged weight that its contacts do not carry, from the DEM's last
  // forces: 1 for a grain in open water, 0 for one at rest on the bed (take_back_supported = false).
  double unsupported(std::size_t k) const;
  static constexpr double kFullWaterShare = 0.25;
  double step_dt_ = 0;    // the fluid step of the current step() (not state: set before use)

  GrainParams gp_;
  FluidConstants fc_;
  double l0_;
  double m_s_;     // grain mass ρ_s π d³/6
  double m_a_;     // added mass C_m ρ π d³/6
  double vol_;     // grain volume π d³/6
  double m_w_;     // water particle mass ρ l0³ (2D: a slab one spacing deep)
  double n0_pnd_, re_f_;
  double n0_f_;    // kernel-weight sum of a full lattice within re_f_ (the water share's reference)
  sediment::DemSolver<2> dem_;

  // Buffers (resized, never shrunk).
  std::vector<int> index_of_id_;      // particle id -> index in the fluid store, -1 none
  std::vector<int> dem_of_id_;        // particle id -> DEM index, -1 none
  std::vector<std::int64_t> want_;    // ids of the fixed particles the DEM needs
  std::vector<std::uint8_t> keep_;
  std::vector<Eigen::Vector2d> uf_, af_, fp_, fl_, v0_, impulse_, load_;
  std::vector<Eigen::Vector2d> pick_;       // where the grain left the bed (or was released)
  std::vector<double> pick_far_, pick_time_;  // farthest from pick_ so far (m), time moving (s)
  std::vector<Rejoin> rejoined_;
  // Whether grain k has left its pocket (rejoin_distance, rejoin_time) and may rejoin the bed.
  bool left_pocket(std::size_t k) const;
  std::vector<double> eps_, slow_;  // slow_: time at rest near anchor_, -1 none
  std::vector<double> water_share_;  // kernel weight of the water within re_f_ over n0_f_ (fluid_at_grains)
  std::vector<Eigen::Vector2d> anchor_;
  // How the fluid acts on a grain this step (fluid_at_grains): no fluid (in air), water in
  // reach (drag, added mass, pressure), or in a submerged pack without water in reach (the
  // buoyancy of the solved pressure only).
  enum class Wetting : std::uint8_t { Dry, Wet, Pack };
  std::vector<Wetting> wet_;
  std::vector<int> touching_;
  std::vector<Eigen::Vector2d> normals_;  // support normals of the grain being tested for resettlement
  std::vector<std::pair<double, int>> cand_;  // drain: (cosine below the grain, fluid index) of trapped water
  std::vector<int> cluster_;              // DEM indices of a resting cluster that rejoins the bed
  std::vector<std::uint8_t> swapped_;  // fluid index -> took part in a pore-water exchange this step
  struct GrainWaterPair {  // a grain-water contact of this step
    int grain, slot;  // DEM index of the grain, index into squeezed_
    double rest;      // distance below which the contact pushes (<= kWaterContact l0)
  };
  struct SqueezedWater {  // a water particle in reach of a grain-water contact this step
    int water;            // index in the fluid store
    Eigen::Vector2d velocity, shift, force;  // over the sub-steps: velocity, displacement, force
    Eigen::Vector2d from_grains;             // impulse of the grain contacts on it
  };
  std::vector<GrainWaterPair> close_;
  std::vector<SqueezedWater> squeezed_;
  struct WaterWall {  // a squeezed water particle and a non-moving solid particle near it
    int slot, solid;  // squeezed_ slot, fluid index of the solid
  };
  std::vector<WaterWall> water_walls_;
  std::vector<int> water_slot_;  // fluid index -> squeezed_ slot, -1 none
  std::vector<Eigen::Vector2d> u_prev_;  // water velocity at the start of the previous step, by id
  std::vector<std::uint8_t> u_prev_t_;   // u_prev_ holds a value for this id
  double dt_prev_ = 0;
};

}  // namespace scour::coupling
