// The slope check (slump.hpp, docs/theory.md "Slopes that slump") on cases/slumping_hole.toml:
// a pre-dug hole with 60 degree flanks in still water slumps in both modes (and relaxes to the
// angle of repose in pickup mode with the repose hold, and in dem mode over seeded runs), and
// the same hole with 20 degree flanks, below the angle of repose, never moves.
#include "../support/bed_profile.hpp"
#include "../support/run_scour.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <sstream>

using namespace scour::testing;

namespace {

constexpr double kRepose = 32.0;  // deg, the case's erosion.repose_angle

// Angle (deg) of the least-squares line through the points of one flank (x below or above
// x_mid) whose height lies between 20 % and 80 % of the way from the hole's floor to the
// level bed.
double flank_deg(const std::vector<std::pair<double, double>>& p, double x_mid, bool left, double floor, double top) {
  const double lo = floor + 0.2 * (top - floor), hi = top - 0.2 * (top - floor);
  double n = 0, mx = 0, mz = 0;
  for (const auto& [x, z] : p)
    if ((x < x_mid) == left && z >= lo && z <= hi) n += 1, mx += x, mz += z;
  if (n < 2) return std::nan("");
  mx /= n, mz /= n;
  double sxz = 0, sxx = 0;
  for (const auto& [x, z] : p)
    if ((x < x_mid) == left && z >= lo && z <= hi) sxz += (x - mx) * (z - mz), sxx += (x - mx) * (x - mx);
  return std::atan(std::abs(sxz / sxx)) * 180.0 / std::numbers::pi;
}

// cases/slumping_hole.toml with its hole's flanks at `deg` degrees instead of 60 (the water
// boxes between the flanks follow); written to dir.
fs::path hole_case(const fs::path& dir, double deg) {
  fs::create_directories(dir);
  std::ifstream in(case_file("slumping_hole.toml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  text = text.substr(0, text.find("[[bed]]"));  // the header, time, particles and tank
  const double top = 0.12, floor = 0.04, run = (top - floor) / std::tan(deg * std::numbers::pi / 180.0);
  const double xl = 0.35 - 0.15 - (deg < 45 ? 0.1 : 0.0), xr = 0.7 - xl;  // wider at the rim for gentle flanks
  std::ostringstream o;
  o << text << "[[bed]]\nsurface = [[0.0, 0.12], [" << xl << ", 0.12], [" << xl + run << ", 0.04], [" << xr - run
    << ", 0.04], [" << xr << ", 0.12], [0.7, 0.12]]\nbase = 0.0\n[bed_profile]\nreference = [[0.0, 0.12], [0.7, 0.12]]\n"
    << "[[water]]\nmin = [0.0, 0.12]\nmax = [0.7, 0.22]\n";
  for (int j = 0; j < 8; ++j) {  // one water box per layer, clear of the flanks
    const double z0 = floor + 0.01 * j;
    const double a = std::ceil((xl + (top - z0) / std::tan(deg * std::numbers::pi / 180.0)) / 0.01 - 1e-9) * 0.01;
    const double b = std::floor((xr - (top - z0) / std::tan(deg * std::numbers::pi / 180.0)) / 0.01 + 1e-9) * 0.01;
    o << "[[water]]\nmin = [" << a << ", " << z0 << "]\nmax = [" << b << ", " << z0 + 0.01 << "]\n";
  }
  o << "[sediment]\nmode = \"dem\"\n[erosion]\nslump = true\nrepose_angle = " << kRepose
    << "\n[output]\nsnapshot_interval = 0.1\nseries_interval = 0.01\n";
  const fs::path file = dir / "hole.toml";
  std::ofstream(file) << o.str();
  return file;
}

struct HoleRun {
  Series s;
  std::map<double, std::vector<std::pair<double, double>>> sand, bed;
};

// mode: dem, pickup, or pickup-repose (pickup with sediment.rheology = repose).
HoleRun run_hole(const fs::path& file, const std::string& mode, const std::string& tag, double end) {
  const fs::path out = scratch("slump_" + tag);
  const bool repose = mode == "pickup-repose";
  char args[160];
  std::snprintf(args, sizeof args, " --quiet --threads 1 --set time.end=%g --set sediment.mode=%s%s", end,
                repose ? "pickup" : mode.c_str(), repose ? " --set sediment.rheology=repose" : "");
  const Result r = run_scour("run " + file.string() + args + " --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  HoleRun run;
  run.s = read_series(out / "series.csv");
  std::ifstream head(out / "bed.csv");
  std::string line;
  std::getline(head, line);
  EXPECT_EQ(line, "time,x,z_bed,z_sand");
  run.sand = profiles(out / "bed.csv", true);
  run.bed = profiles(out / "bed.csv", false);
  return run;
}

}  // namespace

TEST(validation_slump, sixty_degree_flanks_slump_in_both_modes) {
  for (const std::string mode : {"dem", "pickup"}) {
    SCOPED_TRACE(mode);
    const HoleRun r = run_hole(case_file("slumping_hole.toml"), mode, "60_" + mode, 3.0);
    ASSERT_GT(r.s.rows(), 10u);
    const auto& s = r.s;
    EXPECT_GT(s["n_pick_slump"].back(), 20.0) << "the slope check releases the flanks";
    // Still water: only the slope check moves the bed in dem mode. (In pickup mode the heavy
    // liquid that slumps into the hole stirs a flow of its own that picks a few particles:
    // printed, not asserted.)
    if (mode == "dem") {
      EXPECT_EQ(s["n_pick_shear"].back() + s["n_pick_impact"].back(), 0.0);
    }
    for (std::size_t i = 0; i < s.rows(); ++i)
      ASSERT_EQ(s["n_bed"][i] + s["n_sediment"][i] + s["n_removed"][i], s["n_bed"][0] + s["n_sediment"][0]);
    const auto& first = r.sand.begin()->second;
    const auto& last = r.sand.rbegin()->second;
    const double a0 = flank_deg(first, 0.35, true, 0.04, 0.12), b0 = flank_deg(first, 0.35, false, 0.04, 0.12);
    EXPECT_GT(std::min(a0, b0), 50.0) << "the hole starts steep (a 60 deg polyline on the lattice)";
    // The final flanks: measured between the final floor (the deposit) and the level bed.
    double floor = 1e9;
    for (const auto& [x, z] : last)
      if (std::abs(x - 0.35) < 0.1) floor = std::min(floor, z);
    const double a = flank_deg(last, 0.35, true, floor, 0.12), b = flank_deg(last, 0.35, false, floor, 0.12);
    std::printf("%s: %g releases by the slope check, %g picks; flanks %.1f / %.1f deg at t = 0, %.1f / %.1f deg at the end "
                "(floor %.3f m, repose %.0f deg)\n",
                mode.c_str(), s["n_pick_slump"].back(), s["n_pick_shear"].back() + s["n_pick_impact"].back(), a0, b0, a, b, floor, kRepose);
    // pickup: the released heavy liquid spreads, and the flanks end far below the angle of
    // repose in every run. dem: the flank angles at 3 s are a draw of the falling grains,
    // 19–34 deg over 24 seeded members with the default wedge rule (14–57 with the top rule;
    // docs/validation.md "Slopes that slump", scripts/slump_flanks.py): one run's angle is
    // printed above, not asserted; the seeded members are asserted below.
    if (mode == "pickup") {
      EXPECT_LE(a, kRepose + 5) << "left flank steeper than repose + 5 deg";
      EXPECT_LE(b, kRepose + 5) << "right flank steeper than repose + 5 deg";
    }
    // dem: the rims retreat, the far ends of the tank never move. pickup: the released
    // particles are a heavy liquid that holds no slope; it spreads over the floor and the
    // flanks keep failing above it until the deposit has filled the hole (in this tank, up to
    // its ends).
    if (mode == "dem") {
      EXPECT_NEAR(last.front().second, 0.12, 1e-9);
      EXPECT_NEAR(last.back().second, 0.12, 1e-9);
    }
  }
}

// Eight seeded members (seeds 1..8, jitter 0.01 l0, as `scour ensemble` makes them) of the
// 60 degree hole in dem mode to 3 s with the case's defaults: both flanks of each member's
// final sand surface, and each member's releases after 2 s. Asserts what holds for any rule:
// still water picks nothing, particles are conserved, the check releases the flanks and the
// tank's ends never move.
struct DemMembers {
  std::vector<double> flanks;       // deg, two per member
  std::vector<double> late;         // releases by the slope check after 2 s, one per member
  double mean = 0, sd = 0;
  int within = 0;                   // flanks within 5 deg of repose
};
DemMembers dem_members(const std::string& name) {
  constexpr int kMembers = 8;
  const fs::path out = scratch(name);
  const Result r = run_scour("ensemble " + case_file("slumping_hole.toml").string() + " -n " + std::to_string(kMembers) +
                             " --jobs 2 --threads 1 --quiet --set time.end=3 --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  DemMembers d;
  if (r.code != 0) return d;
  for (int m = 1; m <= kMembers; ++m) {
    SCOPED_TRACE("member " + std::to_string(m));
    const fs::path dir = member_dir(out, m);
    const Series s = read_series(dir / "series.csv");
    EXPECT_GT(s.rows(), 10u);
    if (s.rows() <= 10u) return d;
    EXPECT_NEAR(s["time"].back(), 3.0, 1e-9);
    EXPECT_EQ(s["n_pick_shear"].back() + s["n_pick_impact"].back(), 0.0) << "still water: only the slope check moves the bed";
    for (std::size_t i = 0; i < s.rows(); ++i)
      EXPECT_EQ(s["n_bed"][i] + s["n_sediment"][i] + s["n_removed"][i], s["n_bed"][0] + s["n_sediment"][0]);
    double at2 = 0;
    for (std::size_t i = 0; i < s.rows(); ++i)
      if (s["time"][i] <= 2.0 + 1e-9) at2 = s["n_pick_slump"][i];
    EXPECT_GT(at2, 20.0) << "the slope check releases the flanks";
    d.late.push_back(s["n_pick_slump"].back() - at2);
    const auto sand = profiles(dir / "bed.csv", true);
    const auto& last = sand.rbegin()->second;
    double floor = 1e9;
    for (const auto& [x, z] : last)
      if (std::abs(x - 0.35) < 0.1) floor = std::min(floor, z);
    d.flanks.push_back(flank_deg(last, 0.35, true, floor, 0.12));
    d.flanks.push_back(flank_deg(last, 0.35, false, floor, 0.12));
    EXPECT_NEAR(last.front().second, 0.12, 1e-9) << "the tank's ends never move";
    EXPECT_NEAR(last.back().second, 0.12, 1e-9);
  }
  d.mean = sample_mean(d.flanks);
  d.sd = std::sqrt(sample_variance(d.flanks));
  d.within = static_cast<int>(std::count_if(d.flanks.begin(), d.flanks.end(), [](double a) { return std::abs(a - kRepose) <= 5.0; }));
  std::printf("dem, %d members at 3 s: flanks mean %.1f deg, sd %.1f deg, %d of %zu within 5 deg of repose (%.0f deg); "
              "releases after 2 s %.0f-%.0f a member\n",
              kMembers, d.mean, d.sd, d.within, d.flanks.size(), kRepose,
              *std::min_element(d.late.begin(), d.late.end()), *std::max_element(d.late.begin(), d.late.end()));
  return d;
}

TEST(validation_slump, sixty_degree_flanks_in_dem_mode_relax_to_repose_and_rest_with_the_defaults) {
  // One run's flank angle is a draw of how a few dozen grains fall (a flank is eight grains
  // high): the criterion is put on eight seeded members. With the case's defaults, the failing
  // wedge released at once (erosion.slump_release = wedge) and a grain rejoining the bed only
  // once it has left its pocket (sediment.rejoin_time = 0), the mean flank lies within 5 deg
  // of repose, the flanks scatter by less than 5 deg, and the hole comes to rest. With the top
  // rule and the 1 s rejoin fallback of earlier versions the same members' flanks scatter by
  // 9 deg about 38 deg and the releases go on at 14-25 a second; with the wedge and the
  // fallback the flanks are as near repose but the releases go on at 7-16 a member after 2 s
  // (docs/validation.md "Slopes that slump").
  const DemMembers d = dem_members("slump_dem_members");
  ASSERT_EQ(d.flanks.size(), 16u);
  for (double n : d.late) EXPECT_LE(n, 3.0) << "the hole keeps slumping after 2 s";
  EXPECT_NEAR(d.mean, kRepose, 5.0);
  EXPECT_LT(d.sd, 5.0);
}

TEST(validation_slump, sixty_degree_flanks_relax_to_repose_with_the_repose_hold) {
  // pickup mode with sediment.rheology = repose: the released heavy particles that come to
  // rest on stable sand are held, and the hole relaxes to the angle of repose and stops.
  const HoleRun r = run_hole(case_file("slumping_hole.toml"), "pickup-repose", "60_repose", 5.0);
  const auto& s = r.s;
  ASSERT_GT(s.rows(), 100u);
  EXPECT_GT(s["n_pick_slump"].back(), 20.0) << "the slope check releases the flanks";
  for (std::size_t i = 0; i < s.rows(); ++i)
    ASSERT_EQ(s["n_bed"][i] + s["n_sediment"][i] + s["n_removed"][i], s["n_bed"][0] + s["n_sediment"][0]);
  // Nearly at rest: at most three releases over the last two seconds, where the heavy liquid
  // goes on at about 30 a second (a rim particle now and then: docs/validation.md).
  double at3 = -1;
  for (std::size_t i = 0; i < s.rows(); ++i)
    if (s["time"][i] <= 3.0 + 1e-9) at3 = s["n_pick_slump"][i];
  EXPECT_LE(s["n_pick_slump"].back() - at3, 3.0) << "the hole keeps slumping after 3 s";
  const auto& last = r.sand.rbegin()->second;
  double floor = 1e9;
  for (const auto& [x, z] : last)
    if (std::abs(x - 0.35) < 0.1) floor = std::min(floor, z);
  const double a = flank_deg(last, 0.35, true, floor, 0.12), b = flank_deg(last, 0.35, false, floor, 0.12);
  std::printf("pickup, repose hold: %g releases, %g picks; flanks %.1f / %.1f deg at 5 s (floor %.3f m, repose %.0f deg)\n",
              s["n_pick_slump"].back(), s["n_pick_shear"].back() + s["n_pick_impact"].back(), a, b, floor, kRepose);
  EXPECT_NEAR(a, kRepose, 5.0) << "left flank";
  EXPECT_NEAR(b, kRepose, 5.0) << "right flank";
  // The rims retreat; the tank's far ends never move.
  EXPECT_NEAR(last.front().second, 0.12, 1e-9);
  EXPECT_NEAR(last.back().second, 0.12, 1e-9);
}

TEST(validation_slump, twenty_degree_flanks_never_move) {
  const fs::path file = hole_case(scratch("slump_case20"), 20.0);
  for (const std::string mode : {"dem", "pickup", "pickup-repose"}) {
    SCOPED_TRACE(mode);
    const HoleRun r = run_hole(file, mode, "20_" + mode, 1.0);
    ASSERT_GT(r.s.rows(), 10u);
    EXPECT_EQ(r.s["n_pick_slump"].back(), 0.0);
    EXPECT_EQ(r.s["n_pick_shear"].back() + r.s["n_pick_impact"].back(), 0.0);
    const auto& first = r.bed.begin()->second;
    for (const auto& [t, p] : r.bed) {
      ASSERT_EQ(p.size(), first.size());
      for (std::size_t k = 0; k < p.size(); ++k) ASSERT_EQ(p[k].second, first[k].second) << "t = " << t << ", x = " << p[k].first;
    }
    const double a = flank_deg(first, 0.35, true, 0.04, 0.12);
    EXPECT_NEAR(a, 20.0, 3.0) << "the lattice reads the polyline's angle";
  }
}
