// The reference paper's seawall case (cases/seawall_backwash.toml, PAPER.md §5) at CI size:
// the shipped case at l0 = 20 mm. Asserts the discharge over the crest, the pick-up model's
// monotone never-picked bed and that every particle is accounted for, in one pickup run; a
// scour hole in the sand surface where the nappe lands, in a seeded pickup ensemble; and that
// in dem mode resettled grains refill part of the hole.
#include "../support/run_scour.hpp"

#include "scour/scene/case.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

using namespace scour::testing;

namespace {

constexpr double kSpacing = 0.02;  // m, coarse (the shipped case runs at 0.01)
constexpr double kEnd = 6.0;       // s: past the first seconds of the nappe on the sand
// s: the dem run's end. The hole peaks at 6-9 s, and a refill by 6 s is a draw: of 8 seeded
// members at 20 mm (scour ensemble, jitter 0.01 l0), 6 refilled a layer by 6 s, all 8 by 8 s
// (5 and 8 with the over-corrected V-cycle solver).
constexpr double kDemEnd = 8.0;
constexpr double kQ = 0.033;       // m²/s, the paper's unit discharge (the case's inflow)
constexpr double kWall = 0.6;      // m, crest above the toe

std::string coarse_args(const fs::path& out, const std::string& mode, double end = kEnd) {
  char buf[160];
  std::snprintf(buf, sizeof buf, " --quiet --threads 1 --set particles.spacing=%g --set time.end=%g --set sediment.mode=%s",
                kSpacing, end, mode.c_str());
  return "run " + case_file("seawall_backwash.toml").string() + buf + " --out " + out.string();
}

// bed.csv (time,x,z_bed,z_sand): z_bed or z_sand by time, then by column x.
enum class Surface { Bed, Sand };
std::map<double, std::map<double, double>> read_bed_table(const fs::path& file, Surface which) {
  std::map<double, std::map<double, double>> z;
  std::ifstream f(file);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "time,x,z_bed,z_sand");
  while (std::getline(f, line)) {
    double t, x, zb, zs;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &x, &zb, &zs) == 4) z[t][x] = which == Surface::Bed ? zb : zs;
  }
  return z;
}

// The same as one value per snapshot time (in time order) for each column x.
std::map<double, std::vector<double>> read_bed(const fs::path& file, Surface which) {
  std::map<double, std::vector<double>> z;
  for (const auto& [t, row] : read_bed_table(file, which))
    for (const auto& [x, v] : row) z[x].push_back(v);
  return z;
}

void discharge_over_the_crest_is_the_inflow_discharge(const fs::path& out) {
  const Series s = read_series(out / "series.csv");
  ASSERT_GT(s.rows(), 100u);
  // After spin-up (the initial sheet on the land has run off, ~1 s) until the end.
  const double q = time_mean(s, "q_crest", 1.5, kEnd);
  EXPECT_NEAR(q, kQ, 0.1 * kQ) << "mean q over the crest, 1.5 s to " << kEnd << " s";
  // The inflow generated what it promised: particle area = q t to within one column.
  const double made = s["n_generated"].back() * kSpacing * kSpacing;
  EXPECT_NEAR(made, kQ * s["time"].back(), 4 * kSpacing * kSpacing + kQ * 0.02);
}

void every_particle_is_accounted_for(const fs::path& out) {
  const Series s = read_series(out / "series.csv");
  const double moving0 = s["n_water"][0] + s["n_sediment"][0] + s["n_bed"][0];
  const double bed0 = s["n_bed"][0];
  for (std::size_t i = 0; i < s.rows(); ++i) {
    const double now = s["n_water"][i] + s["n_sediment"][i] + s["n_bed"][i];
    ASSERT_EQ(now, moving0 + s["n_generated"][i] - s["n_removed"][i]) << "t = " << s["time"][i];
    ASSERT_EQ(s["n_bed"][i] + s["n_sediment"][i] + s["n_removed_sediment"][i], bed0) << "t = " << s["time"][i];
    ASSERT_LE(s["n_outflow"][i], s["n_removed"][i]);
  }
  EXPECT_GT(s["n_outflow"].back(), 0.0) << "the falling tailwater drains through the outflow";
  // The outflow holds the level it is given: no water stands above it past the boundary.
  // (tailwater_z is 1 m from the wall; the prescribed level is at 2 m, downhill of it.)
  EXPECT_LT(s["tailwater_z"].back(), s["tailwater_z"].front());
}

// The deepest column of the sand surface at time t (the snapshot nearest it), against the
// initial surface, over x <= 1.5 m (as the scour_depth_max probe: the drawdown zone near the
// outflow is not the toe). Returns (depth, x).
std::pair<double, double> deepest_column(const fs::path& bed_csv, double t) {
  auto rows = read_bed_table(bed_csv, Surface::Sand);
  if (rows.empty()) return {0.0, 0.0};
  const double t_first = rows.begin()->first;
  double t_best = -1;
  for (const auto& [tt, zs] : rows)
    if (t_best < 0 || std::abs(tt - t) < std::abs(t_best - t)) t_best = tt;
  double best = -1, x_best = 0;
  for (const auto& [x, z0] : rows[t_first]) {
    if (x > 1.5 || !rows[t_best].count(x)) continue;
    const double d = z0 - rows[t_best][x];
    if (d > best) best = d, x_best = x;
  }
  return {best, x_best};
}

void pickup_never_grows_the_never_picked_bed(const fs::path& out) {
  const Series s = read_series(out / "series.csv");
  for (std::size_t i = 1; i < s.rows(); ++i) {
    ASSERT_LE(s["n_bed"][i], s["n_bed"][i - 1]) << "t = " << s["time"][i];
    ASSERT_GE(s["scour_depth_bed"][i], s["scour_depth_bed"][i - 1]) << "t = " << s["time"][i];
  }
  for (const auto& [x, zs] : read_bed(out / "bed.csv", Surface::Bed))
    for (std::size_t k = 1; k < zs.size(); ++k) ASSERT_LE(zs[k], zs[k - 1] + 1e-12) << "bed regrew at x = " << x;
}

}  // namespace

// One coarse pickup run, three checks (ctest runs every TEST in its own process, and the run
// is the expensive part).
TEST(validation_seawall, pickup_coarse_discharge_and_accounting) {
  const fs::path out = scratch("seawall_pickup");
  const Result r = run_scour(coarse_args(out, "pickup"));
  ASSERT_EQ(r.code, 0) << r.output;
  {
    SCOPED_TRACE("q over the crest");
    discharge_over_the_crest_is_the_inflow_discharge(out);
  }
  {
    SCOPED_TRACE("particle accounting");
    every_particle_is_accounted_for(out);
  }
  {
    SCOPED_TRACE("pickup never grows the bed");
    pickup_never_grows_the_never_picked_bed(out);
  }
}

// The scour hole in pickup mode, from four seeded members at 20 mm (scour ensemble, jitter
// 0.01 l0). One run is a draw: its sand surface moves in whole layers and the hole's depth at
// a given time turns on round-off. Of 24 seeded members, 14 to 16 (two builds) were two layers
// deep at 6 s (mean 0.039-0.043 m), and at 10 s, where the hole is near its peak, 15 of 16
// (mean 0.057 m, std 0.012 m; 16 of 16, 0.063 m and 0.014 m with the wedge release of the
// slope check): so the depth is asked of the members' mean at 10 s, with
// about three standard errors to spare. The deepest column lay within half and one and a half
// times the ballistic landing at 6 s in each of those 16 members, and is asked of each member.
TEST(validation_seawall, pickup_ensemble_digs_where_the_nappe_lands) {
  constexpr int kMembers = 4;
  constexpr double kScourEnd = 10.0;
  const fs::path out = scratch("seawall_pickup_ensemble");
  char buf[200];
  std::snprintf(buf, sizeof buf, " -n %d --jobs 2 --threads 1 --quiet --set particles.spacing=%g --set time.end=%g --set sediment.mode=pickup",
                kMembers, kSpacing, kScourEnd);
  const Result r = run_scour("ensemble " + case_file("seawall_backwash.toml").string() + buf + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  double sum = 0;
  for (int m = 1; m <= kMembers; ++m) {
    SCOPED_TRACE("member " + std::to_string(m));
    const fs::path dir = member_dir(out, m);
    const Series s = read_series(dir / "series.csv");
    ASSERT_GT(s.rows(), 100u);
    sum += s["scour_depth_max"].back();
    // Where a ballistic nappe leaving the crest lands on the toe level: x = u_c sqrt(2 H / g),
    // u_c = q / h_c from the crest probes (means after spin-up); H from the nappe's mid-depth.
    const double q = time_mean(s, "q_crest", 1.5, kEnd);
    const double h = time_mean(s, "crest_h", 1.5, kEnd);
    ASSERT_GT(h, 0.0);
    const double x_land = (q / h) * std::sqrt(2 * (kWall + 0.5 * h) / 9.81);
    const auto [depth, x_deep] = deepest_column(dir / "bed.csv", kEnd);
    EXPECT_GT(x_deep, 0.5 * x_land) << "ballistic landing x = " << x_land << " m";
    EXPECT_LT(x_deep, 1.5 * x_land) << "ballistic landing x = " << x_land << " m";
    std::printf("member %d (l0 = %g m): ballistic landing %.3f m; at %g s the deepest column %.3f m deep at x = %.3f m; "
                "D_s at %g s %.3f m\n", m, kSpacing, x_land, kEnd, depth, x_deep, kScourEnd, s["scour_depth_max"].back());
  }
  EXPECT_GE(sum / kMembers, 2 * kSpacing) << "the members' mean hole is at least two grain layers deep";
}

// A single run at 20 mm is a draw here: its bed-particle D_s moves in whole layers, and whether
// a layer has come back by a given time turns on round-off (a change of the solver's round-off
// took the unperturbed run from a refill to none). So the test runs a three-member seeded
// ensemble and asks the majority. Of 24 seeded members at 20 mm, 20 refilled a layer by 8 s
// with the wedge release of the slope check (21 with the top rule); with a member's chance of
// 5/6, two of three fail together about 7 % of the time that the round-off changes, and never
// for a given build.
TEST(validation_seawall, dem_refills_part_of_the_hole_after_the_peak) {
  const fs::path out = scratch("seawall_dem_ensemble");
  char buf[200];
  std::snprintf(buf, sizeof buf, " -n 3 --jobs 1 --threads 1 --quiet --set particles.spacing=%g --set time.end=%g --set sediment.mode=dem",
                kSpacing, kDemEnd);
  const Result r = run_scour("ensemble " + case_file("seawall_backwash.toml").string() + buf + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  int refilled = 0;
  for (int m = 1; m <= 3; ++m) {
    SCOPED_TRACE("member " + std::to_string(m));
    const Series s = read_series(member_dir(out, m) / "series.csv");
    // Measured on the top of the bed particles (scour_depth_bed), which is what resettlement
    // changes: a grain that rejoins the bed raises it. The sand surface (scour_depth_max) counts
    // the grain as sand as soon as it rests, before it rejoins, and its gauge foot does not
    // enter a pit one column wide, so its peak is lower (one run at 20 mm: 0.028 m against 0.06 m).
    const auto& ds = s["scour_depth_bed"];
    const auto& t = s["time"];
    const double peak = *std::max_element(ds.begin(), ds.end());
    EXPECT_GE(peak, 2 * kSpacing) << "a hole must form before it can refill";
    // Resettled grains refill a hole at least two layers deep by at least one layer: some row
    // has D_s one layer below an earlier one of two layers or more. The slack, a thousandth of
    // a layer, keeps a refill of exactly one layer from failing by the residue of a rejoining
    // grain's push-out to one spacing from the bed (a column refilled by one grain reads up
    // to about 1e-8 m short of a whole layer). The hole refills and is dug again several
    // times in a run, so the refill is looked for over the whole run.
    const double slack = 1e-3 * kSpacing;
    double deepest = 0, refill = 0, refill_at = -1;
    for (std::size_t i = 0; i < ds.size(); ++i) {
      if (deepest >= 2 * kSpacing - slack && deepest - ds[i] > refill) refill = deepest - ds[i], refill_at = t[i];
      deepest = std::max(deepest, ds[i]);
    }
    std::printf("member %d: D_s (bed) peak %.3f m; largest refill of a hole of two layers or more: %.3f m (at t = %.2f s); "
                "D_s on the sand surface: peak %.3f m, end %.3f m\n", m, peak, refill, refill_at,
                *std::max_element(s["scour_depth_max"].begin(), s["scour_depth_max"].end()), s["scour_depth_max"].back());
    refilled += refill >= kSpacing - slack;
  }
  EXPECT_GE(refilled, 2) << "resettled grains refill at least one layer of a hole in most members";
}
