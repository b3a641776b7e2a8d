// The hydrostatic tank for 20 s with the accurate preset at the case's spacing (l0 = 10 mm),
// the presets' stress test (label long: about 5 minutes on one core). At l0 = 20 mm the same run
// gives a worst RMS pressure noise of 2.8 % of rho g h (docs/validation.md). And the dam break
// at l0 = 5 mm with both presets: accurate's front against Martin & Moyce, its energy and its
// column height (about half a minute each).
#include "../support/run_scour.hpp"
#include "../support/water_energy.hpp"

#include "scour/io/snapshot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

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
  EXPECT_LE(worst_noise, 0.01);       // pressure noise <= 1 % of rho g h at every snapshot from 2 s
  EXPECT_LE(worst_speed, 0.005 * c);  // velocity noise <= 0.5 % of sqrt(gh)
}


namespace {
struct DamRun {
  Series series;
  double front_shifted = 0, front_raw = 0, max_energy_ratio = 0;
};

// The shipped dam break (l0 = 5 mm) to 0.45 s, past the last data point with the gate shift,
// with snapshots every 0.01 s for the energy.
DamRun dam_break_5mm(const char* scheme) {
  const auto out = scratch(std::string("dam_5mm_") + scheme);
  const Result r = run_scour("run " + case_file("dam_break.toml").string() + " --quiet --threads 1 --set fluid.scheme=" +
                             scheme + " --set time.end=0.45 --set output.snapshot_interval=0.01 --out " + out.string());
  EXPECT_EQ(r.code, 0) << r.output;
  DamRun d;
  if (r.code != 0) return d;
  d.series = read_series(out / "series.csv");
  d.front_shifted = front_rms_error(d.series, 0.2, kG, 0.175);
  d.front_raw = front_rms_error(d.series, 0.2, kG, 0.0);
  const auto h5 = out / "particles.h5";
  const std::size_t n = scour::io::snapshot_count(h5);
  EXPECT_GE(n, 46u);
  const double e0 = water_energy(scour::io::read_snapshot(h5, 0), kG);
  for (std::size_t k = 1; k < n; ++k)
    d.max_energy_ratio = std::max(d.max_energy_ratio, water_energy(scour::io::read_snapshot(h5, k), kG) / e0);
  return d;
}
}  // namespace

TEST(validation_schemes_long, dam_break_5mm_accurate_front_energy_and_column) {
  const DamRun paper = dam_break_5mm("paper");
  const DamRun accurate = dam_break_5mm("accurate");
  ASSERT_FALSE(paper.series.rows() == 0 || accurate.series.rows() == 0);
  // Column height at the upstream wall: accurate against paper's over the collapse (t <= 0.4 s,
  // T <= 4), RMS difference.
  const auto& tp = paper.series["time"];
  const auto& hp = paper.series["column_h"];
  const auto& ta = accurate.series["time"];
  const auto& ha = accurate.series["column_h"];
  double d2 = 0;
  int m = 0;
  for (std::size_t i = 0; i < ta.size() && ta[i] <= 0.4; ++i) {
    std::size_t k = 1;
    while (k + 1 < tp.size() && tp[k] < ta[i]) ++k;
    const double w = std::clamp((ta[i] - tp[k - 1]) / (tp[k] - tp[k - 1]), 0.0, 1.0);
    const double d = ha[i] - ((1 - w) * hp[k - 1] + w * hp[k]);
    d2 += d * d;
    ++m;
  }
  const double column_rms = std::sqrt(d2 / m);
  std::printf("dam break l0 = 5 mm: front RMS error (T + 0.175 / raw) paper %.1f %% / %.1f %%, accurate %.1f %% / "
              "%.1f %%; max E/E0 paper %.4f, accurate %.4f; column height accurate - paper RMS %.4f m over %d rows\n",
              100 * paper.front_shifted, 100 * paper.front_raw, 100 * accurate.front_shifted, 100 * accurate.front_raw,
              paper.max_energy_ratio, accurate.max_energy_ratio, column_rms, m);
  EXPECT_LE(accurate.front_shifted, 0.03);                  // the criterion for accurate at 5 mm
  EXPECT_LE(accurate.front_shifted, paper.front_shifted);   // and no worse than paper
  // Never more energy than at the start, with no tolerance: the work limiter of the gradient
  // correction keeps the correction from feeding the water energy (without it: 1.015).
  EXPECT_LE(accurate.max_energy_ratio, 1.0);
  // The residual column falls as paper's does, within one particle spacing (the resolution
  // of the height probe) in the RMS.
  EXPECT_LE(column_rms, 0.005);
}
