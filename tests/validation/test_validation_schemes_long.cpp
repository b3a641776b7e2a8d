// The hydrostatic tank for 20 s with the accurate preset at the case's spacing (l0 = 10 mm),
// the presets' stress test (label long: about 5 minutes on one core). At l0 = 20 mm the same run
// gives a worst RMS pressure noise of 2.8 % of rho g h (docs/validation.md).
#include "../support/run_scour.hpp"

#include "scour/io/snapshot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace scour::testing;

namespace {
constexpr double kRho = 1000, kG = 9.81, kH = 0.5;

struct Still {
  double rms_speed = 0, p_noise = 0;
};

// RMS speed of the water, and RMS deviation of its pressure from ρg(h − y) relative to ρgh.
Still still_water(const scour::io::Frame& s) {
  double u2 = 0, dp2 = 0;
  int n = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.kind[i] != 2) continue;
    const double* v = &s.velocity[3 * i];
    u2 += v[0] * v[0] + v[1] * v[1];
    const double dp = s.pressure[i] - kRho * kG * (kH - s.position[3 * i + 1]);
    dp2 += dp * dp;
    ++n;
  }
  return {std::sqrt(u2 / n), std::sqrt(dp2 / n) / (kRho * kG * kH)};
}
}  // namespace

TEST(validation_schemes_long, hydrostatic_accurate_20s_stays_quiet_and_bounded) {
  const auto out = scratch("hydrostatic_20s");
  const Result r = run_scour("run " + case_file("hydrostatic.toml").string() +
                             " --quiet --threads 1 --set fluid.scheme=accurate "
                             " --set time.end=20 --set output.snapshot_interval=1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto h5 = out / "particles.h5";
  const std::size_t n = scour::io::snapshot_count(h5);
  ASSERT_GE(n, 21u);
  const double c = std::sqrt(kG * kH);
  double worst_noise = 0, worst_speed = 0;
  for (std::size_t k = 2; k < n; ++k) {  // from t = 2 s, after the start-up transient
    const Still s = still_water(scour::io::read_snapshot(h5, k));
    worst_noise = std::max(worst_noise, s.p_noise);
    worst_speed = std::max(worst_speed, s.rms_speed);
  }
  const Still end = still_water(scour::io::read_snapshot(h5, n - 1));
  std::printf("accurate, l0 = 10 mm, 2-20 s: worst RMS pressure noise %.2f %% of rho g h, worst RMS speed %.2f %% "
              "of sqrt(gh); at 20 s %.2f %% / %.2f %%\n",
              100 * worst_noise, 100 * worst_speed / c, 100 * end.p_noise, 100 * end.rms_speed / c);
  EXPECT_LE(worst_noise, 0.02);       // the criterion: noise <= 2 % of rho g h
  EXPECT_LE(worst_speed, 0.02 * c);   // bounded: never above 2 % of sqrt(gh) to the end
}

