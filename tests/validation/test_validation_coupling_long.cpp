// The backfill case over six releases (label long, not in CI): grains released over a pre-dug
// hole in still water, in the case and in five copies of it with the release shifted by
// fractions of a spacing (a grain is d = l0 = a tenth of the hole, so one grain more or less in
// a column decides the depth). In every release the particle counts are conserved, grains
// rejoin the bed and the hole ends shallower than it started. How many releases meet the
// backfill criterion (final depth <= half the initial one, the deposit no steeper than the
// angle of repose) is a number that depends on round-off draws, not a pass/fail line: it is
// printed here and measured over twelve releases by scripts/backfill_releases.py
// (docs/validation.md, "What the long tests report"). About 20 s per release on one thread.
#include "../support/backfill_case.hpp"
#include "../support/bed_profile.hpp"
#include "../support/run_scour.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <vector>

using namespace scour::testing;

TEST(validation_coupling_long, backfill_conserves_counts_and_makes_the_hole_shallower_in_every_release) {
  // DEM sand of these contact parameters (μ = 0.5, μ_r = 0.5): 31.8° ± 3° (docs/dem.md §7.1).
  constexpr double kReposeDeg = 35.0;
  // The case, then its release shifted by fractions of a spacing (never by half a spacing:
  // a grain then starts 0.5 l0 from two water particles and the first step blows up).
  const std::vector<std::pair<double, double>> shifts{{0.0, 0.0},       {0.0015, 0.0},    {0.003, 0.0},
                                                      {-0.001, 0.001}, {-0.0025, 0.002}, {-0.004, 0.0015}};
  int passed = 0;
  for (std::size_t k = 0; k < shifts.size(); ++k) {
    const auto [dx, dz] = shifts[k];
    char tag[64];
    std::snprintf(tag, sizeof tag, "release shifted by (%+.4f, %+.4f) m", dx, dz);
    SCOPED_TRACE(tag);
    const auto dir = scratch("backfill_release_" + std::to_string(k));
    const fs::path file = shifted_backfill_case(dir, dx, dz);
    const fs::path out = dir / "out";
    const Result r = run_scour("run " + file.string() + " --quiet --threads 1 --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.output;
    const Series s = read_series(out / "series.csv");
    const auto& bed = s["n_bed"];
    const auto& sed = s["n_sediment"];
    for (std::size_t i = 0; i < s.rows(); ++i)
      ASSERT_EQ(bed[i] + sed[i] + s["n_removed"][i], bed[0] + sed[0]) << "particles lost at t = " << s["time"][i];
    ASSERT_EQ(s["n_water"].back(), s["n_water"].front());
    const double d0 = s["scour_depth_max"].front(), d1 = s["scour_depth_max"].back();
    const auto profile = last_profile(out / "bed.csv");
    ASSERT_FALSE(profile.empty());
    // the hole is 0.1 <= x <= 0.2; its deposit may spill two columns beyond each rim
    const double slope = steepest_slope_deg(profile, 0.08, 0.22, 5);
    const bool ok = d1 <= 0.5 * d0 && slope <= kReposeDeg;
    passed += ok;
    std::printf("%s: %g grains resettled, %g still moving; scour depth %.5f -> %.5f m; steepest deposit slope "
                "%.1f deg (5-column fit): %s\n",
                tag, s["n_resettled"].back(), sed.back(), d0, d1, slope, ok ? "meets the criterion" : "FAILS");
    EXPECT_NEAR(d0, 0.03, 1e-9);
    EXPECT_LT(d1, d0) << "the grains did not fill the hole at all";
    EXPECT_GT(s["n_resettled"].back(), 0.0) << "no grain rejoined the bed";
  }
  std::printf("%d of %zu releases meet the backfill criterion\n", passed, shifts.size());
}
