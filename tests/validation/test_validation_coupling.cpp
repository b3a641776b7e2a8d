// dem mode (docs/coupling.md) at CI length: terminal settling of one grain against the drag
// law, the two-way momentum exchange, and the same erodible case in both sediment modes (with
// the backfill criterion on the dem run).
#include "../support/bed_profile.hpp"
#include "../support/run_scour.hpp"

#include "scour/coupling/grain_forces.hpp"
#include "scour/coupling/simulation.hpp"
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace scour::testing;

namespace {
// Terminal velocity from (ρ_s − ρ) g V = ½ ρ C_d(Re) A w² with the Dallavalle C_d, by
// bisection (an independent evaluation of the law, /work/shared/data/settling.md).
double dallavalle_terminal_velocity(double d, double rho_s, double rho, double nu, double g) {
  const double s = rho_s / rho;
  auto residual = [&](double w) {
    const double cd = std::pow(0.63 + 4.8 / std::sqrt(w * d / nu), 2);
    return 4.0 * (s - 1.0) * g * d / (3.0 * cd) - w * w;
  };
  double lo = 1e-6, hi = 10.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (residual(mid) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

scour::coupling::SimulationConfig config(const scour::scene::Case& c) {
  scour::coupling::SimulationConfig cfg;
  cfg.fluid = c.fluid;
  cfg.probes = c.probes;
  cfg.erosion = c.erosion;
  cfg.erosion_enabled = c.erosion_enabled;
  cfg.sediment_mode = c.sediment_mode == "dem" ? scour::coupling::SedimentMode::Dem : scour::coupling::SedimentMode::Pickup;
  cfg.grains = c.grains;
  for (const auto& q : c.reference_bed) cfg.reference_bed.emplace_back(q[0], q[1]);
  return cfg;
}
}  // namespace

TEST(validation_coupling, terminal_settling_velocity_within_10_percent_of_dallavalle) {
  const double w_law = dallavalle_terminal_velocity(0.01, 2650, 1000, 1e-6, 9.81);
  EXPECT_NEAR(w_law, 0.675, 0.005) << "settling.md gives 0.675 m/s";
  const auto out = scratch("settling_grain");
  const Result r = run_scour("run " + case_file("settling_grain.toml").string() + " --quiet --set time.end=0.45 --out " +
                             out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  // Terminal from ~0.2 s on (the grain is then 0.1 m below its release, 0.4 m above the floor).
  const double w = -time_mean(s, "grain_w", 0.25, 0.45);
  std::printf("terminal settling velocity %.4f m/s, law %.4f m/s, ratio %.3f\n", w, w_law, w / w_law);
  EXPECT_NEAR(w / w_law, 1.0, 0.10);
  EXPECT_EQ(s["n_sediment"].back(), 1.0);
  EXPECT_EQ(s["n_resettled"].back(), 0.0) << "no movable bed: nothing to rejoin";
}

TEST(validation_coupling, coupling_exchange_conserves_momentum_each_step) {
  // The settling grain in a closed tank: walls exert forces, so the water + grain momentum
  // is not conserved; the exchange between them is, every step, to round-off.
  auto c = scour::scene::load_case(case_file("settling_grain.toml"), {{"time.end", "0.15"}});
  scour::coupling::Simulation<2> sim(config(c), scour::scene::build_particles<2>(c));
  ASSERT_NE(sim.grains(), nullptr);
  double worst = 0, total = 0;
  while (sim.time() < c.time_end - 1e-12) {
    sim.step(c.time_end);
    const auto& g = sim.last_grains();
    const double j = g.impulse_on_grains.norm();
    total += j;
    EXPECT_GT(j, 0.0);
    worst = std::max(worst, (g.impulse_on_grains + g.impulse_on_water).norm() / j);
    EXPECT_EQ(g.unmatched.norm(), 0.0);
  }
  std::printf("worst relative residual of the exchange %.3e over %ld steps (total impulse %.3e N s)\n", worst,
              sim.steps(), total);
  EXPECT_LT(worst, 1e-12);
}

TEST(validation_coupling, pickup_never_grows_the_bed_dem_does) {
  // The same erodible case (backfill: a movable bed, erosion on, grains released above a
  // hole) in both modes. Counts: bed + sediment constant in both.
  std::map<std::string, Series> runs;
  std::map<std::string, double> dem_seconds;  // summary.json phase_seconds.dem of each mode
  fs::path dem_out;
  for (const std::string mode : {"pickup", "dem"}) {
    const auto out = scratch("backfill_" + mode);
    if (mode == "dem") dem_out = out;
    const Result r = run_scour("run " + case_file("backfill.toml").string() + " --quiet --set sediment.mode=" + mode +
                               " --out " + out.string());
    ASSERT_EQ(r.code, 0) << mode << ": " << r.output;
    runs[mode] = read_series(out / "series.csv");
    const std::string summary = slurp(out / "summary.json");
    const auto at = summary.find("\"dem\": ");
    ASSERT_NE(at, std::string::npos) << mode << ": summary.json has no phase_seconds.dem";
    dem_seconds[mode] = std::stod(summary.substr(at + 7));
  }
  // The grain phase has its own timer: it runs in dem mode and costs nothing in pickup mode.
  EXPECT_GT(dem_seconds["dem"], 0.0);
  EXPECT_EQ(dem_seconds["pickup"], 0.0);
  for (const auto& [mode, s] : runs) {
    const auto& bed = s["n_bed"];
    const auto& sed = s["n_sediment"];
    for (std::size_t i = 0; i < s.rows(); ++i)
      ASSERT_EQ(bed[i] + sed[i] + s["n_removed"][i], bed[0] + sed[0]) << mode << ": particles lost at t = " << s["time"][i];
  }
  const Series& pk = runs["pickup"];
  for (std::size_t i = 1; i < pk.rows(); ++i) EXPECT_LE(pk["n_bed"][i], pk["n_bed"][i - 1]) << "pickup grew the bed";
  const Series& dm = runs["dem"];
  double grown = 0;
  for (std::size_t i = 1; i < dm.rows(); ++i) grown = std::max(grown, dm["n_bed"][i] - dm["n_bed"][i - 1]);
  EXPECT_GT(grown, 0.0) << "dem: no grain rejoined the bed";
  EXPECT_GT(dm["n_resettled"].back(), 0.0);
  // The backfill criterion of issue 6 on the case itself (the long test adds shifted releases):
  // the hole refilled to at most half its depth, the deposit no steeper than the repose angle
  // of this DEM sand (31.8 ± 3°, docs/dem.md §7.1), over the hole and two columns beyond it.
  EXPECT_LE(dm["scour_depth_max"].back(), 0.5 * dm["scour_depth_max"].front()) << "dem: the hole is not refilled to half";
  EXPECT_LE(steepest_slope_deg(last_profile(dem_out / "bed.csv"), 0.08, 0.22, 5), 35.0) << "dem: deposit too steep";
  std::printf("dem: %g grains resettled; scour depth %.4f -> %.4f m; pickup: %.4f -> %.4f m\n", dm["n_resettled"].back(),
              dm["scour_depth_max"].front(), dm["scour_depth_max"].back(), pk["scour_depth_max"].front(),
              pk["scour_depth_max"].back());
}
