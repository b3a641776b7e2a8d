// The paper's case at its own spacing (l0 = 10 mm, the full 10 s; label long, not in CI): in
// dem mode the grains that settle back refill part of the scour hole after its peak, and more
// of it than pickup mode's heavy liquid does, measured on the sand surface (the paper's D_s
// definition) as the hole's area: over the columns 0.1-0.8 m from the wall, how far the sand
// surface lies below its initial level, summed (scripts/hole_refill.py, docs/validation.md "On
// the sand surface"). A depth reads one column and moves in whole grains; the area sees a grain
// that settles anywhere in the hole. Four seeded members a mode (seeds 1-4, jitter 0.01 l0),
// two at a time on one thread each: about 10 min on two cores.
#include "../support/bed_profile.hpp"
#include "../support/run_scour.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace scour::testing;

namespace {

constexpr int kMembers = 4;
constexpr double kLo = 0.1, kHi = 0.8;  // m from the wall: the hole and its rims

struct Refill {
  std::vector<double> r;  // per member: (peak area - final area) / peak area
  double mean = 0, sd = 0;
};

Refill refills(const std::string& mode) {
  const fs::path out = scratch("seawall_10mm_" + mode);
  const Result run = run_scour("ensemble " + case_file("seawall_backwash.toml").string() + " -n " +
                               std::to_string(kMembers) + " --jobs 2 --threads 1 --quiet --set sediment.mode=" + mode +
                               " --out " + out.string());
  EXPECT_EQ(run.code, 0) << run.output;
  Refill f;
  if (run.code != 0) return f;
  for (int m = 1; m <= kMembers; ++m) {
    const HoleRefill hole = hole_refill(member_dir(out, m) / "bed.csv", kLo, kHi);
    EXPECT_GT(hole.times, 50u) << mode << " member " << m;
    if (hole.times <= 50u) return f;
    EXPECT_GT(hole.peak, 0.0) << mode << " member " << m << ": no hole";
    f.r.push_back(hole.refill());
    std::printf("%s member %d: hole area peak %.5f m2, end %.5f m2, refill %.2f\n", mode.c_str(), m, hole.peak, hole.end, f.r.back());
  }
  f.mean = sample_mean(f.r);
  f.sd = std::sqrt(sample_variance(f.r));
  return f;
}

}  // namespace

TEST(validation_seawall_long, dem_refills_the_hole_after_its_peak_more_than_pickup) {
  const Refill dem = refills("dem");
  const Refill pickup = refills("pickup");
  ASSERT_EQ(dem.r.size(), static_cast<std::size_t>(kMembers));
  ASSERT_EQ(pickup.r.size(), static_cast<std::size_t>(kMembers));
  std::printf("refill of the hole's area after its peak, mean (std) of %d members: dem %.2f (%.2f), pickup %.2f (%.2f)\n",
              kMembers, dem.mean, dem.sd, pickup.mean, pickup.sd);
  // Measured (docs/validation.md): dem 0.27 (0.04), pickup 0.06 (0.06). The dem mean's 95 %
  // interval (Student t, 3 degrees of freedom) lies above 0: the grains that settle back
  // refill the hole. And dem refills more than pickup's heavy liquid, which carries the sand
  // out of the hole and seaward: the paper's "no re-deposition" that dem mode is built to fix.
  constexpr double kT3 = 3.182;  // t_{0.975} for 3 degrees of freedom
  EXPECT_GT(dem.mean - kT3 * dem.sd / std::sqrt(static_cast<double>(kMembers)), 0.0);
  EXPECT_GT(dem.mean, pickup.mean);
}
