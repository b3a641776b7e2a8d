// The DEM time stepper: velocity Verlet over the grain store, contact forces from a
// Verlet neighbour list (cell grid + skin) with per-contact history, walls, sleeping
// grains, and an external-load hook for the fluid coupling. docs/dem.md §3–§5.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "scour/sediment/cell_grid.hpp"
#include "scour/sediment/contact_law.hpp"
#include "scour/sediment/contact_params.hpp"
#include "scour/sediment/grains.hpp"
#include "scour/sediment/walls.hpp"

namespace scour::sediment {

struct SleepParams {
  bool enabled = true;
  double speed = 2.0e-3;      // m/s: |v| and |ω| d/2 below this count as at rest
  double time = 0.1;          // s a grain (and the grains it touches) must stay at rest
  double wake_speed = 1.0e-2; // m/s: an awake grain touching a sleeper faster than this wakes it
  double wake_force = 0.05;   // change of external force, as a fraction of the weight, that wakes
  int check_interval = 10;    // steps between sleep checks
  void validate() const;
};

struct NeighbourParams {
  double skin = 0.2;  // Verlet skin as a fraction of the largest diameter, > 0
  void validate() const;
};

// Per-grain loads from outside the DEM (fluid drag, pressure, buoyancy): empty spans
// mean none; otherwise one entry per grain, held constant over an advance() call.
template <int D>
struct ExternalLoad {
  std::span<const Vec<D>> force;    // N
  std::span<const Spin<D>> torque;  // N m
};

// Restart state of a DemSolver (checkpoint.h5 in dem mode): everything that evolves between
// two step() calls, so that a solver restored from it continues bit for bit. The neighbour
// list is not part of it: it is rebuilt from the positions, the touching contacts' histories
// carried over by grain ids (a rebuild changes no force: every touching pair is in both lists).
template <int D>
struct DemCheckpoint {
  struct Contact {
    std::int64_t a, b;  // grain ids, a < b; a wall contact: (grain id, -1 - wall)
    Vec<D> slip;
    Spin<D> roll;
  };
  Grains<D> grains;
  std::vector<Vec<D>> force, vp, ext_force, ext_at_sleep;
  std::vector<Spin<D>> torque, wp, ext_torque;
  std::vector<double> slow_time;
  std::vector<Contact> contacts;
  std::vector<std::uint8_t> wall_active;
  double time = 0.0, dt_override = 0.0;
  std::uint64_t steps = 0, rebuilds = 0, pair_evals = 0;
  bool forces_valid = false, have_gravity = false, had_load = false;
  Vec<D> last_gravity = Vec<D>::Zero();
};

template <int D>
class DemSolver {
 public:
  using V = Vec<D>;
  using W = Spin<D>;

  DemSolver(Grains<D> grains, ContactParams contact, SleepParams sleep = {},
            NeighbourParams neighbours = {});

  // ---- scene --------------------------------------------------------------------
  Grains<D>& grains() { return g_; }
  const Grains<D>& grains() const { return g_; }
  // Call after adding grains or editing positions/velocities directly.
  void grains_changed();
  std::size_t add_wall(const Wall<D>& w);
  const std::vector<Wall<D>>& walls() const { return walls_; }
  void set_wall_active(std::size_t wall, bool active);
  const ContactParams& contact() const { return cp_; }

  // ---- time step ----------------------------------------------------------------
  // Duration of a collision between the two lightest mobile grains (linear law: exact;
  // Hertz: at contact.impact_velocity).
  double contact_duration() const;
  // t_c / contact.dt_fraction: the DEM step used unless set_dt() overrides it.
  double stable_dt() const;
  void set_dt(double dt);  // dt > 0; 0 returns to stable_dt()
  double dt() const;

  // One velocity-Verlet step of dt() under gravity g and the external load.
  void step(const V& gravity, const ExternalLoad<D>& load = {});
  // n = ceil(dt_total / dt()) equal sub-steps covering dt_total, the load held
  // constant. Returns n.
  int advance(double dt_total, const V& gravity, const ExternalLoad<D>& load = {});

  double time() const { return time_; }
  std::uint64_t steps() const { return steps_; }

  // ---- state and diagnostics ----------------------------------------------------
  const std::vector<V>& force() const { return force_; }    // total force of the last step
  // The external load included in force() (what step() was given for grain i): force() less it
  // and the gravity given is the contact force.
  const V& external_force(std::size_t i) const { return ext_f_last_[i]; }
  const std::vector<W>& torque() const { return torque_; }
  double kinetic_energy() const;  // translational + rotational, mobile grains
  std::size_t awake_count() const { return active_grains_.size(); }
  std::size_t contact_count() const;  // touching grain–grain + grain–wall contacts
  std::uint64_t rebuild_count() const { return rebuilds_; }
  std::uint64_t pair_evaluations() const { return pair_evals_; }  // cumulative work counter
  // History of the grain–grain contact between ids a and b, if they are touching.
  std::optional<ContactHistory<D>> history(std::int64_t a, std::int64_t b) const;
  void wake(std::size_t grain);
  void wake_all();
  void force_rebuild() { need_rebuild_ = true; }

  // ---- restart ------------------------------------------------------------------
  DemCheckpoint<D> checkpoint() const;
  // Replaces the grains and the evolving state; the walls must be the same (count checked).
  // Throws std::invalid_argument when the state's arrays do not match its grain count.
  void restore(const DemCheckpoint<D>& c);

  // ---- coupling hooks -----------------------------------------------------------
  // Removes the grains with keep[i] == 0 (order of the rest preserved). The histories of
  // touching contacts between kept grains survive (they are keyed by grain ids).
  void remove_grains(std::span<const std::uint8_t> keep);
  // Makes grain i fixed (it stops, and collides as an infinitely heavy grain) or mobile.
  void set_fixed(std::size_t i, bool fixed);
  // Appends to `out` the grains touching grain i at the last force evaluation.
  void touching(std::size_t i, std::vector<int>& out) const;

 private:
  // A candidate contact. Its constants are an index into consts_: the pairs of a bed of equal
  // grains share a handful of distinct constant sets, and a pair that carried its own 88
  // bytes of them read twice its size from memory every step (the 1e5-grain bed is bound by
  // that traffic).
  struct Pair {
    int i, j;
    int c = 0;  // consts_[c]
    std::uint8_t touching = 0;
    ContactHistory<D> h;
    V f = V::Zero();
    W ti = W::Zero(), tj = W::Zero();
  };
  struct WallPair {
    int i, w;
    int c = 0;  // consts_[c]
    std::uint8_t touching = 0;
    ContactHistory<D> h;
    V f = V::Zero();
    W t = W::Zero();
  };
  // The index in consts_ of pair_constants(cp_, mass, radius, roll_inertia), added if new
  // (keyed by the arguments' bits: equal arguments give equal constants).
  int intern_constants(double mass, double radius, double roll_inertia);
  struct ConstKey {
    std::uint64_t m, r, ir;  // the bits of mass, radius, roll inertia
    bool operator==(const ConstKey&) const = default;
  };
  struct ConstKeyHash {
    std::size_t operator()(const ConstKey& k) const {
      std::uint64_t h = k.m * 0x9E3779B97F4A7C15ull;
      h ^= (k.r + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2));
      h ^= (k.ir + 0x94D049BB133111EBull + (h << 6) + (h >> 2));
      return static_cast<std::size_t>(h);
    }
  };
  struct Carried {
    std::int64_t a, b;  // ids (a < b), or (grain id, −1 − wall) for walls
    ContactHistory<D> h;
    bool operator<(const Carried& o) const { return a < o.a || (a == o.a && b < o.b); }
  };

  bool awake(int i) const { return !g_.fixed[i] && !g_.sleeping[i]; }
  void resize_per_grain();
  void prepare(const V& gravity, const ExternalLoad<D>& load);
  void rebuild();
  void collect_history();
  void histories(std::vector<Carried>& out) const;
  void rebuild_active_full();
  void rebuild_active_filtered();
  // The contact forces with the normal law cp_.normal; the *_with forms are compiled per law
  // (with_normal_law in contact_law.hpp picks one per call of compute_forces).
  void compute_forces(const V& gravity, const ExternalLoad<D>& load, double hist_dt);
  void evaluate_pair(Pair& p, double hist_dt);
  void evaluate_wall_pair(WallPair& q, double hist_dt);
  template <class Normal>
  void compute_forces_with(const V& gravity, const ExternalLoad<D>& load, double hist_dt);
  template <class Normal>
  void evaluate_pair_with(Pair& p, double hist_dt);
  template <class Normal>
  void evaluate_wall_pair_with(WallPair& q, double hist_dt);
  void gather(int i, const V& gravity, const ExternalLoad<D>& load);
  void wake_checks(const V& gravity, const ExternalLoad<D>& load);
  void sleep_checks(const ExternalLoad<D>& load);
  void activate(int i, const V& gravity, const ExternalLoad<D>& load);
  const ContactHistory<D>* carried(std::int64_t a, std::int64_t b) const;

  Grains<D> g_;
  ContactParams cp_;
  SleepParams sp_;
  NeighbourParams np_;
  std::vector<Wall<D>> walls_;

  double dt_override_ = 0.0;
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t rebuilds_ = 0;
  std::uint64_t pair_evals_ = 0;
  bool need_rebuild_ = true;
  bool carry_ready_ = false;  // carry_ already holds the histories (remove_grains)
  bool forces_valid_ = false;
  bool have_gravity_ = false;
  bool had_load_ = false;
  V last_gravity_ = V::Zero();
  double skin_ = 0.0;

  std::vector<V> force_;
  std::vector<W> torque_;
  std::vector<V> x_ref_;
  std::vector<V> vp_;  // predicted end-of-step velocities (dashpots)
  std::vector<W> wp_;
  std::vector<double> slow_time_;
  std::vector<V> ext_at_sleep_;
  std::vector<V> ext_f_last_;  // external load included in force_/torque_
  std::vector<W> ext_t_last_;

  std::vector<Pair> pairs_;
  std::vector<PairConstants> consts_;        // the distinct constants of pairs_ and wall_pairs_
  std::unordered_map<ConstKey, int, ConstKeyHash> const_index_;  // rebuild's lookup into consts_
  std::vector<int> pair_start_, pair_list_;  // CSR: pairs of each grain, increasing id
  std::vector<WallPair> wall_pairs_;         // sorted by grain
  std::vector<int> wall_start_;              // CSR offsets into wall_pairs_
  std::vector<int> active_grains_, active_pairs_, active_wall_pairs_, mixed_pairs_;
  std::vector<int> to_change_;
  std::vector<Carried> carry_;
  std::vector<int> counts_;
  CellGrid<D> grid_;
};

extern template class DemSolver<2>;
extern template class DemSolver<3>;

}  // namespace scour::sediment
