// Fluid validation at CI resolution (label validation): hydrostatic tank in 2D and 3D, and the
// dam break against Martin & Moyce (1952). The full-resolution versions are in
// test_validation_fluid_long.cpp.
#include "../support/run_scour.hpp"

#include "scour/io/snapshot.hpp"

#include <gtest/gtest.h>

using namespace scour::testing;

TEST(validation_fluid, hydrostatic_tank_2d) {
  const auto out = scratch("hydrostatic");
  const Result r = run_scour("run " + case_file("hydrostatic.toml").string() + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  // Water particles within one spacing of the floor sit at z = l0/2 on average.
  const double rho = 1000, g = 9.81, h = 0.5, l0 = 0.01;
  const double p_ref = rho * g * (h - 0.5 * l0);
  const double p = time_mean(s, "p_bottom_mean", 1.5, 2.0);
  EXPECT_NEAR(p, p_ref, 0.05 * p_ref) << "mean bottom pressure over 1.5-2 s";
  EXPECT_EQ(s["n_water"].back(), s["n_water"].front());
  EXPECT_EQ(s["n_removed"].back(), 0.0) << "a particle left the tank";
  // Every water particle is still inside the tank at the end.
  const auto last = scour::io::read_snapshot(out / "particles.h5", scour::io::snapshot_count(out / "particles.h5") - 1);
  for (std::size_t i = 0; i < last.size(); ++i)
    if (last.kind[i] == 2) {
      EXPECT_GT(last.position[3 * i], 0.0);
      EXPECT_LT(last.position[3 * i], 0.5);
      EXPECT_GT(last.position[3 * i + 1], 0.0);
    }
}

TEST(validation_fluid, hydrostatic_tank_3d_coarse) {
  const auto out = scratch("hydrostatic3d");
  const auto file = out.string() + ".toml";
  {
    std::ofstream f(file);
    f << "[case]\ndimension = 3\n[time]\nend = 0.5\n[particles]\nspacing = 0.02\n"
         "[[tank]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.2, 0.2, 0.3]\n"
         "[[water]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.2, 0.2, 0.2]\n"
         "[[probe]]\nname = \"p_bottom_mean\"\ntype = \"mean_pressure\"\nmin = [0.0, 0.0, 0.0]\nmax = [0.2, 0.2, 0.02]\n";
  }
  const Result r = run_scour("run " + file + " --quiet --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  const double p_ref = 1000 * 9.81 * (0.2 - 0.01);
  EXPECT_NEAR(time_mean(s, "p_bottom_mean", 0.25, 0.5), p_ref, 0.05 * p_ref);
  EXPECT_EQ(s["n_removed"].back(), 0.0);
}

TEST(validation_fluid, dam_break_front_coarse) {
  const auto out = scratch("dam_break");
  const Result r = run_scour("run " + case_file("dam_break.toml").string() +
                             " --quiet --set particles.spacing=0.01 --set time.end=0.4 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  int n = 0;
  const double e_shift = front_rms_error(s, 0.2, 9.81, 0.175, &n);
  const double e_raw = front_rms_error(s, 0.2, 9.81, 0.0);
  std::printf("dam break l0 = 10 mm: front RMS error %.1f %% (T + 0.175), %.1f %% (no shift), %d points\n",
              100 * e_shift, 100 * e_raw, n);
  EXPECT_GE(n, 12);
  EXPECT_LE(e_shift, 0.10);
  // The column height at the wall falls monotonically in the first 0.3 s (no spurious rebound).
  const auto& t = s["time"];
  const auto& h = s["column_h"];
  for (std::size_t i = 10; i < t.size() && t[i] < 0.3; ++i) EXPECT_LE(h[i], h[i - 10] + 0.005) << "t = " << t[i];
}

// The dam break with the SPS turbulence model (fluid.turbulence = "sps"): the front keeps the
// criterion of the plain run, and the model is active. A surge 2 m/s fast and 0.1 m deep
// shears at 20 1/s on average, so the largest eddy viscosity must exceed (C_s l0)² × 10 1/s.
TEST(validation_fluid, dam_break_front_coarse_with_sps) {
  const auto out = scratch("dam_break_sps");
  const Result r = run_scour("run " + case_file("dam_break.toml").string() +
                             " --quiet --set particles.spacing=0.01 --set time.end=0.4 --set fluid.turbulence=sps --out " +
                             out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  const double e_shift = front_rms_error(s, 0.2, 9.81, 0.175);
  std::printf("dam break l0 = 10 mm, SPS: front RMS error %.1f %% (T + 0.175)\n", 100 * e_shift);
  EXPECT_LE(e_shift, 0.10);
  const std::string summary = slurp(out / "summary.json");
  const auto at = summary.find("\"eddy_viscosity_max\": ");
  ASSERT_NE(at, std::string::npos) << "summary.json has no eddy_viscosity_max";
  const double nu_t = std::stod(summary.substr(at + 22));
  const double cs_l0 = 0.12 * 0.01;
  std::printf("largest eddy viscosity %.3g m2/s = (C_s l0)^2 x %.0f 1/s\n", nu_t, nu_t / (cs_l0 * cs_l0));
  EXPECT_GT(nu_t, cs_l0 * cs_l0 * 10.0);
  // And bounded: 1e-2 m2/s would take a strain rate of ~7000 1/s, ten times 3.5 m/s across
  // half a spacing; only a blown-up velocity field has that.
  EXPECT_LT(nu_t, 1e-2);
  // Without the model there is no eddy viscosity to report.
  const auto plain = scratch("dam_break_no_sps");
  ASSERT_EQ(run_scour("run " + case_file("dam_break.toml").string() +
                      " --quiet --set particles.spacing=0.02 --set time.end=0.02 --out " + plain.string())
                .code,
            0);
  EXPECT_EQ(slurp(plain / "summary.json").find("eddy_viscosity_max"), std::string::npos);
}

TEST(validation_fluid, unknown_turbulence_model_is_a_one_line_error) {
  const auto out = scratch("dam_break_bad_turbulence");
  const Result r = run_scour("run " + case_file("dam_break.toml").string() + " --quiet --set fluid.turbulence=les --out " +
                             out.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("fluid.turbulence"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sps"), std::string::npos) << r.output;  // says what is expected
}

// summary.json "memory": the resident memory after the 100th step and at the end. Every buffer
// is sized by the particle count, which a closed tank keeps, so the run must not grow after
// its first steps (a leak of one neighbour row per step would add ~1 MiB over these ~1300 steps).
TEST(validation_fluid, memory_is_reported_and_does_not_grow_with_run_length) {
  const auto out = scratch("dam_break_memory");
  const Result r = run_scour("run " + case_file("dam_break.toml").string() +
                             " --quiet --threads 1 --set particles.spacing=0.01 --set time.end=1.0 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string summary = slurp(out / "summary.json");
  auto number = [&](const std::string& key) {
    const auto at = summary.find("\"" + key + "\": ");
    EXPECT_NE(at, std::string::npos) << "summary.json has no " << key;
    return at == std::string::npos ? -1.0 : std::stod(summary.substr(at + key.size() + 4));
  };
  const double early = number("rss_early_mib"), end = number("rss_end_mib"), per = number("bytes_per_particle");
  std::printf("resident memory: %.2f MiB after 100 steps, %.2f MiB at the end; %.0f bytes per particle\n", early, end, per);
  EXPECT_GT(early, 0.0);
  EXPECT_LE(end - early, 0.5);
  EXPECT_NEAR(number("growth_mib"), end - early, 1e-9);
  // The second half of the run (from the first step past 0.5 s) against its end.
  const double half = number("rss_half_mib");
  EXPECT_GE(half, early);
  EXPECT_GE(number("half_time"), 0.5);
  EXPECT_LT(number("half_time"), 0.52);
  EXPECT_NEAR(number("growth_second_half_mib"), end - half, 1e-9);
  EXPECT_LE(end - half, 0.25);
  EXPECT_GT(per, 100.0);  // a particle's state alone (position, velocity, pressure, PND, ...) is ~70 bytes
}

// The wall_pressure probe, a pressure gauge on a wall: in a still tank its faces on the side
// wall read the hydrostatic pressure at their height, and a face above the water reads 0.
TEST(validation_fluid, wall_pressure_gauges_read_the_hydrostatic_pressure) {
  const auto out = scratch("wall_gauges");
  const std::string file = (out.parent_path() / "wall_gauges.toml").string();
  {
    std::ofstream f(file);
    f << "[time]\nend = 1.0\n[particles]\nspacing = 0.02\n[fluid]\nscheme = \"accurate\"\n"
         "[[tank]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.6]\n"
         "[[water]]\nmin = [0.0, 0.0]\nmax = [0.4, 0.4]\n";
    // faces 40 mm high on the left wall (its surface particles sit at x = -l0/2)
    for (const auto& [name, y0] : {std::pair{"p_low", 0.06}, std::pair{"p_mid", 0.22}, std::pair{"p_dry", 0.46}})
      f << "[[probe]]\nname = \"" << name << "\"\ntype = \"wall_pressure\"\nmin = [-0.02, " << y0 << "]\nmax = [0.0, "
        << y0 + 0.04 << "]\n";
    f << "[output]\nseries_interval = 0.01\n";
  }
  const Result r = run_scour("run " + file + " --quiet --threads 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const Series s = read_series(out / "series.csv");
  const double rho_g = 1000 * 9.81, h = 0.4;
  for (const auto& [name, yc] : {std::pair{"p_low", 0.08}, std::pair{"p_mid", 0.24}}) {
    const double p = time_mean(s, name, 0.5, 1.0), ref = rho_g * (h - yc);
    std::printf("%s: %.0f Pa against rho g (h - y) = %.0f Pa\n", name, p, ref);
    EXPECT_NEAR(p, ref, 0.05 * rho_g * h) << name << ", face centred at y = " << yc;
  }
  EXPECT_EQ(time_mean(s, "p_dry", 0.5, 1.0), 0.0) << "a gauge above the water reads nothing";
}
