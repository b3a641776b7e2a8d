// Erosion validation at CI length (label validation): the erodible dam break in pickup mode,
// and heavy sediment particles settling in still water.
#include "../support/run_scour.hpp"

#include "scour/coupling/simulation.hpp"
#include "scour/scene/build.hpp"
#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

using namespace scour::testing;

TEST(validation_erosion, dam_break_scours_where_the_flow_is_fast) {
  const auto out = scratch("dam_break_erodible");
  const Result r = run_scour("run " + case_file("dam_break_erodible.toml").string() +
                             " --quiet --set time.end=0.3 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  const auto& sed = s["n_sediment"];
  const auto& bed = s["n_bed"];
  ASSERT_GT(s.rows(), 10u);
  EXPECT_EQ(sed.front(), 0.0);
  EXPECT_GE(sed.back(), 20.0) << "the surge should pick up grains";
  for (std::size_t i = 1; i < s.rows(); ++i) {
    EXPECT_GE(sed[i], sed[i - 1]) << "pickup mode: grains never rejoin the bed (t = " << s["time"][i] << ")";
    EXPECT_EQ(sed[i] + bed[i] + s["n_removed"][i], sed[0] + bed[0]) << "bed + sediment conserved";
  }
  EXPECT_GT(s["scour_depth_max"].back(), 0.0);
  EXPECT_LT(s["bed_volume"].back(), s["bed_volume"].front());

  // bed.csv: per column, the bed never rises; the scour lies where the surge runs fast
  // (downstream of the column), not under the slow foot of the column at the wall.
  std::ifstream f(out / "bed.csv");
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "time,x,z_bed,z_sand");
  std::map<double, std::vector<double>> z_by_x;  // in time order
  double t_last = 0;
  while (std::getline(f, line)) {
    double t, x, z;
    double zs;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &x, &z, &zs), 4) << line;
    z_by_x[x].push_back(z);
    t_last = t;
  }
  EXPECT_NEAR(t_last, 0.3, 1e-9);
  double drop_wall = 0, drop_downstream = 0;
  for (const auto& [x, z] : z_by_x) {
    for (std::size_t k = 1; k < z.size(); ++k) EXPECT_LE(z[k], z[k - 1] + 1e-12) << "bed regrew at x = " << x;
    EXPECT_NEAR(z.front(), 0.05, 1e-9);
    const double drop = z.front() - z.back();
    if (x < 0.1) drop_wall = std::max(drop_wall, drop);
    if (x > 0.3 && x < 0.7) drop_downstream = std::max(drop_downstream, drop);
  }
  EXPECT_EQ(drop_wall, 0.0) << "no scour under the column foot, where the water is slow";
  EXPECT_GE(drop_downstream, 0.02) << "at least two grain layers gone where the surge runs";
}

// erosion.start_time: before it the rules neither sample nor fire, so until then the run is
// the same, bit for bit, as one with a fixed bed (erosion.enabled = false); after it the bed
// erodes (this surge picks its first grains by 0.08 s when erosion starts at 0).
TEST(validation_erosion, nothing_is_picked_before_the_start_time) {
  const std::string c = case_file("dam_break_erodible.toml").string() +
                        " --quiet --threads 1 --set particles.spacing=0.01 --set time.end=0.35 --set output.series_interval=0.01";
  const auto late = scratch("erosion_start_late"), fixed = scratch("erosion_start_fixed");
  ASSERT_EQ(run_scour("run " + c + " --set erosion.start_time=0.2 --out " + late.string()).code, 0);
  ASSERT_EQ(run_scour("run " + c + " --set erosion.enabled=false --out " + fixed.string()).code, 0);
  const Series a = read_series(late / "series.csv"), b = read_series(fixed / "series.csv");
  ASSERT_EQ(a.rows(), b.rows());
  std::size_t before = 0;
  for (std::size_t i = 0; i < a.rows(); ++i) {
    if (a["time"][i] > 0.2 - 1e-9) break;
    ++before;
    EXPECT_EQ(a["n_pick_shear"][i] + a["n_pick_impact"][i], 0.0) << "t = " << a["time"][i];
    for (const auto& name : a.names)
      if (name != "wall_s") {
        EXPECT_EQ(a[name][i], b[name][i]) << name << " at t = " << a["time"][i];
      }
  }
  EXPECT_GE(before, 20u);
  EXPECT_GT(a["n_pick_shear"].back() + a["n_pick_impact"].back(), 10.0) << "the surge erodes once erosion starts";
  EXPECT_EQ(b["n_pick_shear"].back() + b["n_pick_impact"].back(), 0.0);
}

TEST(validation_erosion, sediment_particles_sink_and_rest_on_the_bottom) {
  // Still water 0.2 m deep in a 0.3 m tank; a 3 x 3 block of water particles at mid-depth
  // becomes sediment (rho_s = 2650) at t = 0. They sink at about g (1 - rho/rho_s) and must
  // end on the floor, at rest.
  const char* text = R"(
[time]
end = 1.5
[particles]
spacing = 0.01
[[tank]]
min = [0.0, 0.0]
max = [0.3, 0.3]
[[water]]
min = [0.0, 0.0]
max = [0.3, 0.2]
)";
  const scour::scene::Case c = scour::scene::load_case_text(text, "settling.toml");
  auto p = scour::scene::build_particles<2>(c);
  int made = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& x = p.position[i];
    if (p.kind[i] == scour::fluid::Kind::Water && std::abs(x[0] - 0.155) < 0.012 && std::abs(x[1] - 0.125) < 0.012) {
      p.kind[i] = scour::fluid::Kind::Sediment;
      ++made;
    }
  }
  ASSERT_EQ(made, 9);
  scour::coupling::SimulationConfig cfg;
  cfg.fluid = c.fluid;
  scour::coupling::Simulation<2> sim(cfg, std::move(p));
  EXPECT_EQ(sim.skipped().front(), "erosion (no movable bed)");
  double lowest_mid = 1;
  std::map<std::int64_t, scour::fluid::Vec<2>> at_12;  // sediment positions at t = 1.2 s
  while (sim.time() < c.time_end - 1e-12) {
    sim.step(std::min(c.time_end, sim.time() + 0.05));
    if (std::abs(sim.time() - 1.2) < 1e-9)
      for (std::size_t i = 0; i < sim.particles().size(); ++i)
        if (sim.particles().kind[i] == scour::fluid::Kind::Sediment) at_12[sim.particles().id[i]] = sim.particles().position[i];
    if (std::abs(sim.time() - 0.15) < 0.026)
      for (std::size_t i = 0; i < sim.particles().size(); ++i)
        if (sim.particles().kind[i] == scour::fluid::Kind::Sediment)
          lowest_mid = std::min(lowest_mid, sim.particles().position[i][1]);
  }
  EXPECT_LT(lowest_mid, 0.11) << "sinking: lower than the start (0.115) by t = 0.15 s";
  // At rest on the bottom: over the last 0.3 s no grain moved up or down by a quarter of a
  // spacing or more (while sinking the lowest fell about 0.03 m in 0.15 s), and on average
  // the grains move slower than the still water's own noise (MPS water is never perfectly
  // still). Along the floor a grain drifts with that noise: pickup-mode sediment is heavy
  // water, with no friction on the floor, and the drift is round-off's to decide: the
  // largest of the nine went from under 0.01 m to 0.0101 m in 0.3 s when the store's
  // periodic reorder began to follow the current positions (the same sums, in another
  // particle order). The window was 0.9-1.2 s until the block-SSOR solver became the default:
  // with it one grain was still dropping into the single bottom layer at 0.9 s (7.7 -> 4.1 mm
  // above the floor wall), while ten other solver and tolerance draws passed. From 1.2 s on,
  // the same bound holds for all eleven (cg-jacobi, cg-ssor, cg-amg, cholmod, cg-ic at 1e-8;
  // cg-ssor at 3e-8, 1e-9, 1e-10; cg-jacobi at 3e-8, 1e-9; cg-amg at 1e-10).
  const auto& q = sim.particles();
  int seen = 0;
  double sed_speed = 0, water_speed2 = 0, drift = 0;
  int n_water = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (q.kind[i] == scour::fluid::Kind::Water) water_speed2 += q.velocity[i].squaredNorm(), ++n_water;
    if (q.kind[i] != scour::fluid::Kind::Sediment) continue;
    ++seen;
    EXPECT_LT(q.position[i][1], 0.035) << "not on the bottom: three grain layers at most";
    ASSERT_TRUE(at_12.count(q.id[i]));
    EXPECT_LT(std::abs(q.position[i][1] - at_12[q.id[i]][1]), 0.0025) << "still sinking or bouncing at t = 1.2-1.5 s";
    drift = std::max(drift, std::abs(q.position[i][0] - at_12[q.id[i]][0]));
    sed_speed += q.velocity[i].norm() / 9;
  }
  EXPECT_EQ(seen, 9);
  const double water_rms = std::sqrt(water_speed2 / n_water);
  std::printf("lowest grain at t = 0.125-0.175 s: %.4f m (start 0.115 m)\n", lowest_mid);
  std::printf("settled grains: mean speed %.4f m/s, still water RMS speed %.4f m/s, largest drift along the floor %.4f m\n",
              sed_speed, water_rms, drift);
  EXPECT_LT(sed_speed, water_rms) << "grains move more than the still water's noise";
}
