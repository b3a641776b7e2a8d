#pragma once
// The paper's erosion (pick-up) model, PAPER.md §4, eqs. (6)-(13) (after Gotoh et al. 2002):
// near-bed velocity in the frame of the local bed slope, time averages (10) over windows of
// N_k + 1 MPS steps (the paper's form) or of a span of simulated time sampled on a fixed clock,
// shear pick-up (9), impact pick-up (11), re-exposure of the dummies behind a picked
// particle (13). 2D. The pure functions are the equations; ErosionModel keeps the per-particle
// ring buffers and applies the rules once per MPS step.
#include "scour/core/names.hpp"
#include "scour/coupling/bed.hpp"
#include "scour/fluid/neighbour_grid.hpp"

#include <array>
#include <span>
#include <string>
#include <vector>

namespace scour::coupling {

// What the averaging windows of (10)-(11) count (erosion.window).
enum class WindowMode {
  Time,   // spans of simulated time, sampled every sample_interval s whatever the MPS step
  Steps,  // the paper's literal form: N_k + 1 MPS steps, one sample per step
};
// How (11) differences the averaged normal velocity [interpretation, PAPER.md §4].
enum class ImpactDifference {
  Window,  // mean of the last window of samples minus the mean of the window before it
  Step,    // literal: running mean now minus running mean one sample (step) earlier
};
enum class ReleaseVelocity { Rest, Flow };  // velocity a picked particle starts with
enum class BedNormal { Up, Water };         // erosion.normal
// The case file's words (erosion.window, .impact_difference, .release_velocity, .shear_speed).
inline constexpr std::array kWindowModeNames{core::Named{WindowMode::Time, "time"},
                                             core::Named{WindowMode::Steps, "steps"}};
inline constexpr std::array kImpactDifferenceNames{core::Named{ImpactDifference::Window, "window"},
                                                   core::Named{ImpactDifference::Step, "step"}};
inline constexpr std::array kReleaseVelocityNames{core::Named{ReleaseVelocity::Rest, "rest"},
                                                  core::Named{ReleaseVelocity::Flow, "flow"}};
inline constexpr std::array kBedNormalNames{core::Named{BedNormal::Up, "up"}, core::Named{BedNormal::Water, "water"}};
inline constexpr std::array kShearSpeedNames{core::Named{true, "absolute"}, core::Named{false, "signed"}};  // shear_absolute

struct ErosionParams {
  double u_bcr = 0.8;           // m/s, eq. (9) (Lane 1955)
  double v_bcr = 0.9;           // m/s, eq. (11) (Gotoh et al. 2002)
  WindowMode window = WindowMode::Time;
  int shear_steps = 50;         // N_k of the shear average, eq. (10) (steps mode)
  int impact_steps = 10;        // N_k of the impact average (steps mode)
  // Time mode: window spans (s) and the sample clock. A span T holds round(T / tau) + 1
  // samples: the paper's N_k intervals at the MPS step the seawall case takes at
  // l0 = 10 mm (5-6e-4 s), 50 x 5e-4 = 0.025 s and 10 x 5e-4 = 0.005 s (docs/theory.md).
  double shear_window = 0.025;
  double impact_window = 0.005;
  double sample_interval = 5e-4;  // tau
  double re_velocity = 2.1;     // × l0: water particles averaged in eqs. (6)-(8)
  double re_slope = 2.1;        // × l0: surface bed particles in the slope fit
  double re_expose = 2.1;       // × l0: reach of eq. (13)
  bool shear_absolute = true;   // (9) compares |ū_b| (false: signed ū_b, flow towards +tangent only)
  ImpactDifference impact_difference = ImpactDifference::Window;
  bool full_window = true;      // a rule needs its whole averaging window sampled since exposure
  ReleaseVelocity release = ReleaseVelocity::Flow;
  // The outward normal of the slope fit: up (the paper: always the upward one, wrong on
  // vertical and overhanging faces) or water (the side away from the bed particles around).
  BedNormal normal = BedNormal::Water;
  void validate() const;        // throws std::invalid_argument naming the key
  // Samples in the shear and in the impact window: N_k + 1 (steps) or round(T / tau) + 1.
  int shear_samples() const;
  int impact_samples() const;
};

// ---- the equations ------------------------------------------------------------------------

// Local bed slope θ (rad) from the least-squares line (CGAL linear_least_squares_fitting_2)
// through the given surface points. Sign as in eqs. (6)-(7): θ > 0 where the bed descends
// towards +x, so that the tangent is (cos θ, −sin θ) and the outward normal (sin θ, cos θ).
// Fewer than two points: 0 (a level bed).
double local_bed_slope(std::span<const Vec2> surface_points);

struct NearBedVelocity {
  double u_b = 0;  // tangential, eq. (6)
  double v_b = 0;  // normal (positive away from the bed), eq. (7)
  int count = 0;   // water particles in the average
};
// Eqs. (6)-(8): the uniform-weight mean of the water velocities, rotated into the bed frame.
// No water particle in reach: u_b = v_b = 0 (no flow, no shear).
NearBedVelocity near_bed_velocity(double theta, std::span<const Vec2> water_velocities);

// Eq. (9): shear pick-up.
bool shear_pickup(double u_b_mean, const ErosionParams& e);
// Eq. (11): impact pick-up from the averaged normal velocity now and `earlier`.
bool impact_pickup(double v_b_mean_now, double v_b_mean_earlier, const ErosionParams& e);

// Eq. (10), causal form: the mean of the last n values of a ring of capacity `cap` whose
// newest value has sequence number count-1 (values older than the ring are gone).
double ring_mean(std::span<const double> ring, long count, int n, int skip_newest = 0);

// ---- the model ----------------------------------------------------------------------------

struct ErosionReport {
  int picked_shear = 0;   // this step, by rule (9)
  int picked_impact = 0;  // this step, by rule (11) alone
  int picked_slump = 0;   // this step, released by the slope check (slump.hpp)
  int exposed = 0;        // dummies turned into surface particles by (13)
  int rewetted = 0;       // this step, covered particles water reached again (ErosionModel::apply)
};

class ErosionModel {
 public:
  // Takes the movable bed of `p` (flag::movable_bed); no bed: empty() and apply does nothing.
  ErosionModel(const ErosionParams& e, double spacing, const fluid::Particles<2>& p);

  bool empty() const { return bed_.empty(); }
  const MovableBed& bed() const { return bed_; }
  const ErosionParams& params() const { return e_; }

  // One MPS step, from time - dt to `time`: evaluates (6)-(7) at every surface bed particle
  // from the water particles in `list` (a neighbour list of `p` at its current order, cutoff
  // >= re_velocity l0), updates the averages and applies (9), (11), (13) to `p`. Picked
  // particles become Sediment and lose flag::movable_bed; they never return.
  // Steps mode: one sample per call, time and dt unused. Time mode: one sample at every
  // k sample_interval in (time - dt, time], interpolated linearly between the value at the end
  // of the previous call and this one's (held at this one's for a particle exposed since, or
  // when the previous call did not end at time - dt), the rules tested after every sample.
  ErosionReport apply(fluid::Particles<2>& p, const fluid::NeighbourList& list, double time, double dt);

  // Releases the bed particle of `slot` (a surface particle still in the bed) as a pick does:
  // it becomes Sediment with the given velocity and leaves the bed, and the dummies within
  // r_e d of it are exposed (13). Call locate(p) before the slots' indices are read again.
  void release(fluid::Particles<2>& p, int slot, const Vec2& velocity, ErosionReport& rep);
  // The rule of apply() that is the bed's own, not the pick-up model's, for steps on which the
  // pick-up rules are off (erosion.enabled = false, before erosion.start_time): a particle that
  // resettle's cover check made a dummy is a surface particle again once water comes within
  // kExposedToWater l0 of it. Does nothing while no slot is covered.
  ErosionReport rewet_only(fluid::Particles<2>& p, const fluid::NeighbourList& list);
  bool any_covered() const;
  // Finds the bed's particles in the current store (MovableBed::locate).
  void locate(const fluid::Particles<2>& p) { bed_.locate(p); }

  // ---- dem mode (resettlement) -----------------------------------------------------------
  // A slot for a released grain that was never bed (so that it can join the bed later).
  void add_slot(std::int64_t id, const Vec2& x);
  // Particle i (a grain at rest, already turned into a surface bed particle of kind
  // WallSurface with flag::movable_bed) rejoined the bed at its position. Its slot moves
  // there with an empty averaging window, and the bed surface particles within r_e of it
  // that are no longer exposed become inner particles (Dummy): a surface particle is covered
  // when the PND of the fixed particles around it reaches cover_ratio n0 (the inner rows of
  // the initial lattice have 0.99 n0, its top row 0.68 n0) and no water particle is closer
  // to it than 1.5 spacings. `re_pnd` (× l0, as FluidParams::re_pnd) and `n0` are the PND's
  // radius and lattice value; `list` is a neighbour list of p (cutoff >= re_pnd l0). Returns
  // the number of particles covered.
  int resettle(fluid::Particles<2>& p, std::size_t i, const fluid::NeighbourList& list, double re_pnd,
               double n0, double cover_ratio);

  // Slope θ last used at a slot (for tests and diagnostics).
  double slope(int slot) const { return theta_[static_cast<std::size_t>(slot)]; }
  long total_shear() const { return total_shear_; }
  long total_impact() const { return total_impact_; }
  long total_rewetted() const { return total_rewetted_; }  // covered particles exposed again (rewet)

  // Restart state: the averaging windows, slopes and totals, and the bed's own state. The
  // bed geometry itself is rebuilt from the case. set_state takes a state of this model's
  // shape (as state() gives it; the checkpoint module checks that before).
  struct State {
    std::vector<double> ring_u, ring_v;  // slot-major rings of u_b and v_b samples
    std::vector<long> samples;
    // Time mode: the sample clock and the values at the end of the last call.
    long next_sample = -1;               // k of the next sample time k tau; -1: not started
    double last_time = 0;                // `time` of the last call
    std::vector<double> last_u, last_v;
    std::vector<std::uint8_t> has_last;  // last_u/v hold this slot's value at last_time
    std::vector<double> theta;
    std::vector<Vec2> flow;
    bool slopes_dirty = true;
    long total_shear = 0, total_impact = 0;
    std::vector<std::uint8_t> covered;  // per slot: made a dummy by resettle's cover check
    long total_rewetted = 0;
    MovableBed::State bed;
  };
  State state() const;
  void set_state(State s);

 private:
  enum class Pick : std::uint8_t { None, Shear, Impact };  // the rule that picked a slot this step
  void update_slopes(const fluid::Particles<2>& p);
  void resize_slots();
  void expose(fluid::Particles<2>& p, int slot, ErosionReport& rep);
  void forget(std::size_t slot);  // an empty window: the slot has just become surface
  // A water particle of j's row in the list within kExposedToWater l0 of x.
  bool water_within(const fluid::Particles<2>& p, const fluid::NeighbourList& list, std::size_t j, const Vec2& x) const;
  static constexpr double kExposedToWater = 1.5;  // × l0
  // Re-exposes the covered slots that water has reached again (apply()).
  void rewet(fluid::Particles<2>& p, const fluid::NeighbourList& list, ErosionReport& rep);
  // Records one sample (u_b, v_b) at slot s and tests (9) and (11) on the windows then.
  Pick sample(std::size_t s, double u_b, double v_b);

  ErosionParams e_;
  double l0_;
  MovableBed bed_;
  int nu_, nv_;                    // samples in the shear and the impact window
  int skip_;                       // (11): samples between the two means compared
  int cap_u_, cap_v_;              // ring capacities
  std::vector<double> ring_u_, ring_v_;  // slot-major rings of u_b and v_b samples
  std::vector<long> samples_;      // samples since the slot became surface
  std::vector<double> theta_;
  std::vector<Vec2> flow_;         // mean near-bed water velocity of the last sample
  long next_sample_ = -1;          // time mode: the sample clock (State::next_sample)
  double last_time_ = 0;
  std::vector<double> last_u_, last_v_;
  std::vector<std::uint8_t> has_last_;
  std::vector<Pick> pick_;
  // Slots that resettle's cover check made inner particles, and are still: apply() makes one
  // a surface particle again when water comes within kExposedToWater of it.
  std::vector<std::uint8_t> covered_;
  std::vector<std::vector<Vec2>> scratch_;  // per thread: fit points / water velocities
  std::vector<int> near_;                   // resettle: slots near the new bed particle
  bool slopes_dirty_ = true;
  long total_shear_ = 0, total_impact_ = 0, total_rewetted_ = 0;
};

}  // namespace scour::coupling
