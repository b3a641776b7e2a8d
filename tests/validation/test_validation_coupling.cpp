// dem mode (docs/coupling.md) at CI length: terminal settling of one grain against the drag
// law, the two-way momentum exchange, and the same erodible case in both sediment modes (with
// the backfill criterion on the dem run).
#include "../support/backfill_case.hpp"
#include "../support/bed_profile.hpp"
#include "../support/run_scour.hpp"
#include "../support/settling.hpp"

#include "scour/coupling/grain_forces.hpp"
#include "scour/coupling/simulation.hpp"
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

using namespace scour::testing;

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
  scour::coupling::Simulation<2> sim(tank_config(c), scour::scene::build_particles<2>(c));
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
  // hole) in both modes, dem also with the release shifted by 1.5 and 3 mm (the long test's
  // first three releases). Counts: bed + sediment constant in every run.
  struct Run {
    std::string tag;
    Series s;
    fs::path out;
    double dem_seconds = 0;  // summary.json phase_seconds.dem
  };
  std::vector<Run> runs;
  const std::vector<std::pair<std::string, double>> plan{{"pickup", 0.0}, {"dem", 0.0}, {"dem", 0.0015}, {"dem", 0.003}};
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const auto& [mode, dx] = plan[k];
    Run run;
    run.tag = mode + " release +" + std::to_string(dx * 1e3).substr(0, 3) + " mm";
    const auto dir = scratch("backfill_" + mode + "_" + std::to_string(k));
    const fs::path file = dx == 0.0 ? case_file("backfill.toml") : shifted_backfill_case(dir, dx, 0.0);
    run.out = dir / "out";
    const Result r = run_scour("run " + file.string() + " --quiet --set sediment.mode=" + mode + " --out " + run.out.string());
    ASSERT_EQ(r.code, 0) << run.tag << ": " << r.output;
    run.s = read_series(run.out / "series.csv");
    const std::string summary = slurp(run.out / "summary.json");
    const auto at = summary.find("\"dem\": ");
    ASSERT_NE(at, std::string::npos) << run.tag << ": summary.json has no phase_seconds.dem";
    run.dem_seconds = std::stod(summary.substr(at + 7));
    runs.push_back(std::move(run));
  }
  // The grain phase has its own timer: it runs in dem mode and costs nothing in pickup mode.
  EXPECT_EQ(runs[0].dem_seconds, 0.0);
  for (const Run& run : runs) {
    const Series& s = run.s;
    const auto& bed = s["n_bed"];
    const auto& sed = s["n_sediment"];
    for (std::size_t i = 0; i < s.rows(); ++i)
      ASSERT_EQ(bed[i] + sed[i] + s["n_removed"][i], bed[0] + sed[0]) << run.tag << ": particles lost at t = " << s["time"][i];
  }
  const Series& pk = runs[0].s;
  for (std::size_t i = 1; i < pk.rows(); ++i) EXPECT_LE(pk["n_bed"][i], pk["n_bed"][i - 1]) << "pickup grew the bed";
  EXPECT_GE(pk["scour_depth_bed"].back(), pk["scour_depth_bed"].front()) << "pickup grew the never-picked bed";
  // The backfill criterion (the long test asks it of six releases, each): the hole
  // refilled to at most half its depth, the deposit no steeper than the repose angle of this
  // DEM sand (31.8 +- 3 deg, docs/dem.md section 7.1), over the hole and two columns beyond it.
  // One release alone is a draw: over twelve releases 8 or 9 meet it (docs/coupling.md
  // section 6), so here two of the three must.
  int met = 0;
  for (std::size_t k = 1; k < runs.size(); ++k) {
    const Series& dm = runs[k].s;
    EXPECT_GT(runs[k].dem_seconds, 0.0) << runs[k].tag;
    double grown = 0;
    for (std::size_t i = 1; i < dm.rows(); ++i) grown = std::max(grown, dm["n_bed"][i] - dm["n_bed"][i - 1]);
    EXPECT_GT(grown, 0.0) << runs[k].tag << ": no grain rejoined the bed";
    EXPECT_GT(dm["n_resettled"].back(), 0.0) << runs[k].tag;
    const double d0 = dm["scour_depth_max"].front(), d1 = dm["scour_depth_max"].back();
    const double slope = steepest_slope_deg(last_profile(runs[k].out / "bed.csv"), 0.08, 0.22, 5);
    const bool ok = d1 <= 0.5 * d0 && slope <= 35.0;
    met += ok;
    EXPECT_LT(d1, d0) << runs[k].tag << ": the hole is not refilled at all";
    std::printf("%s: %g grains resettled; scour depth %.4f -> %.4f m; steepest deposit slope %.1f deg: %s\n",
                runs[k].tag.c_str(), dm["n_resettled"].back(), d0, d1, slope, ok ? "meets the criterion" : "does not");
  }
  EXPECT_GE(met, 2) << "dem: fewer than two of three releases refill the hole to half, no steeper than repose";
  std::printf("pickup: scour depth %.4f -> %.4f m (sand surface), %.4f -> %.4f m (never-picked bed)\n",
              pk["scour_depth_max"].front(), pk["scour_depth_max"].back(), pk["scour_depth_bed"].front(),
              pk["scour_depth_bed"].back());
}
