// The reference paper's seawall case (cases/seawall_backwash.toml, PAPER.md §5) at CI size:
// the shipped case at l0 = 20 mm. Asserts the discharge over the crest, the pick-up model's
// monotone never-picked bed and that every particle is accounted for, in one pickup run; a
// scour hole in the sand surface where the nappe lands, in a seeded pickup ensemble; and, at
// the shipped 10 mm, that in dem mode grains that settle back refill part of the hole.
#include "../support/bed_profile.hpp"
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

// dem mode at the paper's own spacing (l0 = 10 mm, the full 10 s), one seeded member (seed 1,
// jitter 0.01 l0, as `scour ensemble` makes its member 1): the grains that settle back refill part
// of the hole after its peak, on the sand surface (the paper's D_s definition), and the grains
// that rejoin the bed have mostly left their pocket. At 20 mm the hole is two or three grains
// deep and its refill a draw (of 24 seeded members 12 had refilled 5 % of its area or more); at
// 10 mm the eight seeded members (seeds 1-8) refilled 20-32 % of it (seed 1: 31 %), and 72-83 %
// of their rejoins lay a diameter or more from where the grain left the bed (39-54 % with the
// 1 s rejoin fallback of earlier versions, sediment.rejoin_time = 1; docs/validation.md "On the
// sand surface"). About 150 s on one thread.
TEST(validation_seawall, dem_refills_the_hole_after_its_peak_with_grains_that_left_their_pocket) {
  constexpr double kL0 = 0.01;            // m: the shipped case's spacing, d = l0
  constexpr double kLo = 0.1, kHi = 0.8;  // m from the wall: the hole and its rims
  const fs::path out = scratch("seawall_dem_10mm");
  const Result r = run_scour("run " + case_file("seawall_backwash.toml").string() +
                             " --threads 1 --quiet --set sediment.mode=dem --set case.seed=1 --set particles.jitter=0.01 --out " +
                             out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  ASSERT_GT(s.rows(), 100u);
  EXPECT_NEAR(s["time"].back(), 10.0, 1e-6);
  const double peak_depth = *std::max_element(s["scour_depth_max"].begin(), s["scour_depth_max"].end());
  EXPECT_GE(peak_depth, 2 * kL0) << "a hole at least two grains deep must form before it can refill";
  // The hole's area below the initial sand surface: its peak and its end.
  const HoleRefill hole = hole_refill(out / "bed.csv", kLo, kHi);
  ASSERT_GT(hole.times, 50u);
  ASSERT_GT(hole.peak, 0.0);
  const double refill = hole.refill();
  // Rejoins: how far each grain was from where it left the bed when it rejoined.
  std::ifstream f(out / "rejoined.csv");
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "id,x_from,z_from,x_to,z_to,distance,moving_time");
  int rejoins = 0, far = 0;
  while (std::getline(f, line)) {
    long id;
    double x0, z0, x1, z1, dist, moving;
    if (std::sscanf(line.c_str(), "%ld,%lf,%lf,%lf,%lf,%lf,%lf", &id, &x0, &z0, &x1, &z1, &dist, &moving) != 7) continue;
    ++rejoins;
    far += dist >= kL0 - 1e-9;
  }
  std::printf("dem, 10 mm, seed 1: D_s peak %.3f m, end %.3f m; hole area peak %.5f m2 (t = %.2f s), end %.5f m2, "
              "refill %.2f; %d rejoins, %d of them a diameter or more from their pick\n",
              peak_depth, s["scour_depth_max"].back(), hole.peak, hole.t_peak, hole.end, refill, rejoins, far);
  EXPECT_GE(refill, 0.1) << "grains that settle back refill a tenth of the hole's area after its peak";
  ASSERT_GT(rejoins, 20) << "grains rejoin the bed";
  // 72-83 % over seeds 1-8 (mean 77 %, sd 4 %); 39-54 % with the 1 s fallback.
  EXPECT_GE(far, 0.6 * rejoins) << "most rejoined grains have left their pocket";
}
