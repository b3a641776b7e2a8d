// The impact rule, eq. (11), on cases/plunging_jet.toml (pickup mode): a sheet falls 0.3 m
// onto a bare sand bed. The rule compares the mean normal velocity of two consecutive windows,
// so it digs when the jet's front lands and hardly at all once the jet stands steadily on the
// bed, where the shear rule goes on (docs/validation.md "Why the impact rule hardly fires").
#include "../support/run_scour.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

using namespace scour::testing;

TEST(validation_impact_rule, a_landing_jet_front_digs_by_impact_and_a_standing_jet_by_shear) {
  const fs::path out = scratch("plunging_jet");
  const Result r = run_scour("run " + case_file("plunging_jet.toml").string() + " --quiet --threads 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  const auto& t = s["time"];
  const auto& impact = s["n_pick_impact"];
  std::size_t first = 0;
  while (first < s.rows() && impact[first] == 0) ++first;
  ASSERT_LT(first, s.rows()) << "the impact rule never fired";
  // The sheet leaves the ledge at 1.1 m/s already running: its front falls 0.3 m in about
  // sqrt(2 0.3 / g) = 0.25 s (plus the run to the edge).
  EXPECT_GT(t[first], 0.2);
  EXPECT_LT(t[first], 0.45);
  std::size_t soon = first;
  while (soon + 1 < s.rows() && t[soon + 1] <= t[first] + 0.15) ++soon;
  const double by_arrival = impact[soon], total = impact.back();
  std::printf("impact picks: first at %.3f s, %g within 0.15 s of it, %g in all; shear picks %g; "
              "D_s %.4f m at %.3f s, %.4f m at the end\n",
              t[first], by_arrival, total, s["n_pick_shear"].back(), s["scour_depth_max"][soon], t[soon],
              s["scour_depth_max"].back());
  EXPECT_GE(by_arrival, 10.0) << "the landing front must dig by impact";
  EXPECT_GE(by_arrival, 0.5 * total) << "most impact picks come with the front";
  EXPECT_GE(s["scour_depth_max"][soon], 0.01) << "the landing front digs at least one layer";
  // Afterwards the standing jet digs by shear.
  EXPECT_GT(s["n_pick_shear"].back() - s["n_pick_shear"][soon], 2 * (total - by_arrival));
}

// The same jet in dem mode, the landing front on freshly released grains. The reaction of the
// grains' pressure force is taken back from the water around them (`balanced`: 0.91 F_p of the
// flow; `balanced-still`: the still-water buoyancy's excess). Taken back in full from the one or
// two water particles that reach a pocket of released grains, it followed their own
// acceleration and ran away (the run stopped unstable at 0.37 s with `balanced`); taken back in
// proportion to the water around each grain, both forms must run through the landing and the
// standing jet, grains dug and every bed particle accounted for.
namespace {
void survives_the_landing(const std::string& reaction) {
  const fs::path out = scratch("plunging_jet_dem_" + reaction);
  const std::string set = reaction.empty() ? "" : " --set sediment.pressure_reaction=" + reaction;
  const Result r = run_scour("run " + case_file("plunging_jet.toml").string() + " --quiet --threads 1 --set sediment.mode=dem" +
                             set + " --set time.end=1.0 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  const double bed0 = s["n_bed"][0];
  double picked = 0;
  for (std::size_t i = 0; i < s.rows(); ++i) {
    // every bed particle is in the bed, a grain, or counted as removed
    ASSERT_EQ(s["n_bed"][i] + s["n_sediment"][i] + s["n_removed_sediment"][i], bed0) << "t = " << s["time"][i];
    picked = s["n_pick_impact"][i] + s["n_pick_shear"][i];
  }
  std::printf("dem plunging jet, %s: %.0f picks by 1 s, %.0f grains moving at the end\n",
              reaction.empty() ? "default reaction" : reaction.c_str(), picked, s["n_sediment"].back());
  EXPECT_GT(s["n_pick_impact"].back(), 0.0) << "the landing front digs";
  EXPECT_GT(s["time"].back(), 0.99);
}
}  // namespace

TEST(validation_impact_rule, dem_mode_survives_the_landing_with_the_default_reaction) { survives_the_landing(""); }

TEST(validation_impact_rule, dem_mode_survives_the_landing_with_the_still_water_reaction) {
  survives_the_landing("balanced-still");
}

// The feedback showed in every seeded member, not only in the run as shipped: with the
// take-back in full, 16 of 16 seeded members stopped unstable at 0.32-0.69 s (docs/validation.md
// "Why the impact rule hardly fires"). Four seeded members to 1 s must all complete.
TEST(validation_impact_rule, dem_mode_seeded_members_all_survive_the_landing) {
  const fs::path out = scratch("plunging_jet_dem_members");
  const Result r = run_scour("ensemble " + case_file("plunging_jet.toml").string() +
                             " -n 4 --jobs 2 --threads 1 --quiet --set sediment.mode=dem --set time.end=1.0 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out / "members.csv");
  std::string line;
  std::getline(in, line);  // header
  int completed = 0, rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    if (line.find(",completed,") != std::string::npos) ++completed;
    else ADD_FAILURE() << "member did not complete: " << line;
  }
  EXPECT_EQ(rows, 4);
  EXPECT_EQ(completed, 4);
}
