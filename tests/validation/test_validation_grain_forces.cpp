// dem mode (docs/coupling.md §2-3): the forces between one grain and the water, measured.
// - the water-side momentum budget of a settling grain: what the exchange returns and what the
//   grain's cell in the pressure equation gives the water, against the grain's weight;
// - the terminal velocity at two density ratios against the Dallavalle drag law (bisection);
// - a grain resting on the floor in still water: the water as still as without it, and the
//   floor carrying the grain's submerged weight on top of the hydrostatic load.
#include "../support/resting_grain.hpp"
#include "../support/run_scour.hpp"
#include "../support/settling.hpp"

#include "scour/coupling/grain_forces.hpp"
#include "scour/coupling/simulation.hpp"
#include "scour/fluid/operators.hpp"
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

using namespace scour::testing;
using V2 = Eigen::Vector2d;

namespace {
constexpr double kG = 9.81, kRho = 1000.0, kD = 0.01;
const double kVol = std::numbers::pi * kD * kD * kD / 6.0;  // the grain's volume (a sphere)

// The force the driven particles (grains) exert on the water through the pressure gradient:
// −Σ_water V_w (∇p_i − ∇p_i without the grains' pressures), V_w = l0³ (2D: a slab one spacing
// deep), with the solver's own gradient operator on the solved pressure.
V2 cell_force_on_water(const scour::coupling::Simulation<2>& sim) {
  const auto& p = sim.particles();
  const auto& fp = sim.fluid().params();
  const double l0 = fp.spacing, re = fp.re_pnd * l0;
  const std::size_t n = p.size();
  std::vector<std::uint8_t> use(n), use_no_grain(n), want(n);
  for (std::size_t i = 0; i < n; ++i) {
    use[i] = scour::fluid::has_pressure(p.kind[i]);
    use_no_grain[i] = use[i] && !(p.flags[i] & scour::fluid::flag::driven);
    want[i] = p.kind[i] == scour::fluid::Kind::Water;
  }
  std::vector<scour::fluid::Vec<2>> g1(n), g0(n);
  const auto& list = sim.fluid().grid().short_list();
  scour::fluid::gradient<2>(p.position, list, p.pressure, use, want, re, sim.fluid().ref_pnd().n0, l0,
                            fp.scheme.gradient, g1, fp.scheme.gradient_correction);
  scour::fluid::gradient<2>(p.position, list, p.pressure, use_no_grain, want, re, sim.fluid().ref_pnd().n0, l0,
                            fp.scheme.gradient, g0, fp.scheme.gradient_correction);
  V2 f = V2::Zero();
  for (std::size_t i = 0; i < n; ++i)
    if (want[i]) f -= l0 * l0 * l0 * (g1[i] - g0[i]);
  return f;
}

struct Settling {
  double w = 0;            // terminal velocity (m/s, downward positive)
  V2 exchange, cell;       // mean force on the water over the window (N): the exchange, the grain's cell
  V2 on_grain;             // mean fluid force on the grain (N): exchanged + left to the cell
  double cell2 = 0;        // mean square of the cell's vertical force (N²)
  int steps = 0;
};

// The settling grain of cases/settling_grain.toml at density rho_s, over the window [t0, t1].
Settling settle(const std::string& reaction, double rho_s, double t0, double t1) {
  auto c = scour::scene::load_case(case_file("settling_grain.toml"),
                                   {{"time.end", std::to_string(t1)},
                                    {"sediment.density", std::to_string(rho_s)},
                                    {"sediment.pressure_reaction", "\"" + reaction + "\""}});
  scour::coupling::Simulation<2> sim(tank_config(c), scour::scene::build_particles<2>(c));
  Settling r;
  r.exchange.setZero();
  r.cell.setZero();
  r.on_grain.setZero();
  double tw = 0, zw0 = 0, zw1 = 0;
  while (sim.time() < t1 - 1e-12) {
    const double before = sim.time();
    sim.step(t1);
    const double dt = sim.time() - before;
    if (sim.time() < t0) continue;
    const auto& g = sim.grains()->dem().grains();
    std::size_t k = 0;
    while (g.fixed[k]) ++k;
    if (tw == 0) zw0 = g.position[k].y();
    zw1 = g.position[k].y();
    r.exchange += sim.last_grains().impulse_on_water;
    r.on_grain += sim.last_grains().impulse_on_grains + sim.last_grains().pressure_on_grains;
    const V2 fc = cell_force_on_water(sim);
    r.cell += dt * fc;
    r.cell2 += dt * fc.y() * fc.y();
    ++r.steps;
    tw += dt;
  }
  r.exchange /= tw;
  r.on_grain /= tw;
  r.cell /= tw;
  r.cell2 /= tw;
  std::printf("cell force: mean %.3e N, rms %.3e N, %d steps: standard error %.3e N (uncorrelated)\n", r.cell.y(),
              std::sqrt(r.cell2), r.steps, std::sqrt((r.cell2 - r.cell.y() * r.cell.y()) / r.steps));
  r.w = (zw0 - zw1) / tw;
  return r;
}
}  // namespace

TEST(validation_grain_forces, settling_grain_within_3_percent_of_dallavalle_at_two_density_ratios) {
  // pressure_reaction = balanced; terminal from ~0.2 s at s = 2.65, from ~0.25 s at s = 1.5.
  struct Case {
    double rho_s, t0, t1;
  };
  for (const Case& cs : {Case{2650.0, 0.25, 0.45}, Case{1500.0, 0.3, 0.6}}) {
    const double w_law = dallavalle_terminal_velocity(kD, cs.rho_s, kRho, 1e-6, kG);
    const Settling f = settle("balanced", cs.rho_s, cs.t0, cs.t1);
    std::printf("s = %.2f, pressure_reaction = balanced: w = %.4f m/s, law %.4f m/s (ratio %.4f); on the water: "
                "exchange %.3e N, cell %.3e N\n",
                cs.rho_s / kRho, f.w, w_law, f.w / w_law, f.exchange.y(), f.cell.y());
    EXPECT_NEAR(f.w / w_law, 1.0, 0.03) << "s = " << cs.rho_s / kRho;
  }
}

TEST(validation_grain_forces, water_receives_the_settling_grains_weight_once_with_balanced_reaction) {
  // At terminal velocity the water must receive the grain's weight m_s g: the reaction of the
  // drag (= submerged weight) and of the buoyancy. Measured: the exchange's impulse and the
  // force of the grain's cell through the pressure gradient (cell_force_on_water), at s = 2.65.
  // exchange counts the buoyancy twice (once in each), field counts a whole cell of water's,
  // balanced takes the cell's excess over the sphere back through the exchange.
  const double weight = 2650.0 * kVol * kG;
  double sum[3] = {0, 0, 0};
  int m = 0;
  for (const char* mode : {"exchange", "field", "balanced"}) {
    const Settling f = settle(mode, 2650.0, 0.25, 0.45);
    sum[m] = -(f.exchange.y() + f.cell.y());
    // the grain's side, whatever the form: at terminal velocity the fluid carries its weight
    EXPECT_NEAR(f.on_grain.y() / weight, 1.0, 0.05) << mode;
    std::printf("pressure_reaction = %s: w = %.4f m/s; on the water: exchange %.3e N + cell %.3e N = %.3e N, %.3f "
                "times the grain's weight %.3e N; the fluid on the grain %.3e N\n",
                mode, f.w, f.exchange.y(), f.cell.y(), -sum[m], sum[m] / weight, weight, f.on_grain.y());
    ++m;
  }
  EXPECT_GT(sum[0] / weight, 1.5) << "exchange: the buoyancy's reaction twice";
  EXPECT_GT(sum[1] / weight, 1.2) << "field: a cell of water's buoyancy, (6/pi) times the sphere's";
  EXPECT_NEAR(sum[2] / weight, 1.0, 0.10) << "balanced: the grain's weight";
}

// Each quantity from six seeded members, because one run is a draw: the still water's own rms
// speed differs by several per cent between members (0.058-0.064 m/s), and the unperturbed run
// without a grain happened to be a quiet one (0.050 m/s), which made a single run with a grain
// look 14 % livelier.
TEST(validation_grain_forces, grain_resting_on_the_floor_is_carried_with_its_submerged_weight_and_leaves_the_water_as_still) {
  // "Under it": the floor. The force the floor receives from the grain is its contact reaction
  // (the DEM statics of a grain at rest: m_s g − F_p); it must be the submerged weight, i.e.
  // F_p the buoyancy ρ V g. The water's pressure on the floor particles under it (within
  // ±1.5 l0), relative to the floor 5-9 l0 to either side, must not change with the grain: its
  // noise in this MPS (tens of Pa between runs) is of the size of the submerged weight over
  // three particles, so it is compared as the mean of the members.
  constexpr int kMembers = 6;
  const double submerged = resting_grain_submerged_weight();
  auto stats = [](const std::vector<double>& v) { return std::make_pair(sample_mean(v), std::sqrt(sample_variance(v))); };
  std::vector<double> none_rms, none_window, none_floor;
  for (int seed = 1; seed <= kMembers; ++seed) {
    const Resting r = rest(false, "balanced", seed);
    none_rms.push_back(r.rms), none_window.push_back(r.window), none_floor.push_back(r.floor);
  }
  const auto [none_mean, none_sd] = stats(none_rms);
  for (const char* reaction : {"balanced", "exchange", "field", "balanced-still"}) {
    std::vector<double> rms, window, floor, support;
    for (int seed = 1; seed <= kMembers; ++seed) {
      const Resting r = rest(true, reaction, seed);
      rms.push_back(r.rms), window.push_back(r.window), floor.push_back(r.floor), support.push_back(r.support / submerged);
      EXPECT_NEAR(r.support / submerged, 1.0, 0.05) << reaction << ", member " << seed;
    }
    const auto [mean, sd] = stats(rms);
    // The ratio of the means and its standard error (the two ensembles are independent).
    const double ratio = mean / none_mean;
    const double se = ratio * std::sqrt((sd * sd) / (mean * mean) + (none_sd * none_sd) / (none_mean * none_mean)) /
                      std::sqrt(static_cast<double>(kMembers));
    const auto [w, w_sd] = stats(window);
    const auto [w0, w0_sd] = stats(none_window);
    const auto [fl, fl_sd] = stats(floor);
    const auto [fl0, fl0_sd] = stats(none_floor);
    std::printf("  contact reaction %.4f of the submerged weight (mean over the members); floor load (x in 0-0.2 m) with "
                "the grain less without: %.5f N (sd %.5f, %.5f), the buoyancy rho V g %.5f N\n",
                stats(support).first, fl - fl0, fl_sd, fl0_sd, kRho * kVol * kG);
    std::printf("pressure_reaction = %s, %d members each: rms water speed %.4f m/s (sd %.4f) against %.4f (sd %.4f) "
                "without the grain, ratio %.3f +- %.3f (one standard error); pressure on the floor under it relative "
                "to the floor beside it %.1f Pa (sd %.1f) against %.1f Pa (sd %.1f) without it (the submerged weight "
                "over three particles: %.1f Pa)\n",
                reaction, kMembers, mean, sd, none_mean, none_sd, ratio, se, w, w_sd, w0, w0_sd, submerged / (3 * 1e-4));
    EXPECT_LT(ratio, 1.05) << reaction << ": the resting grain stirs the water";
    // The default's floor under the grain: hydrostatic, since the grain's submerged weight goes
    // through its contact. Three standard errors of the difference of the two ensembles' means
    // (about 6.6 Pa); taking the cell's excess back from a supported grain read -37 Pa.
    if (std::string(reaction) == "balanced") {
      const double se_w = std::sqrt((w_sd * w_sd + w0_sd * w0_sd) / kMembers);
      EXPECT_LT(std::abs(w - w0), 20.0) << "Pa: the water's pressure under a resting grain is hydrostatic (standard error "
                                        << se_w << " Pa)";
    }
  }
}
