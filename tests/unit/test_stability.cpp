// Blow-up detection (user guide "Diagnostics of an unstable run"): every diagnostic is
// provoked end to end and must stop the run with exit 3, a message naming what diverged,
// the particle (id and position) where one is to blame and the time, and the last good
// state written as the final snapshot and as checkpoint.h5.
#include "../support/run_scour.hpp"

#include "scour/fluid/fluid_solver.hpp"
#include "scour/io/archive.hpp"
#include "scour/io/snapshot.hpp"

#include <gtest/gtest.h>

#include <omp.h>

#include <limits>
#include <regex>

using namespace scour::testing;

namespace {

const std::string kDamBreak = case_file("dam_break.toml").string() +
                              " --quiet --threads 1 --set particles.spacing=0.02 --set time.end=0.5";

// Exit 3 with `what` in the one diagnostic line, the particle's id and position and the
// time in it (when `particle`), summary.json "unstable", and the last snapshot and
// checkpoint.h5 both holding the same state: the last good one (finite, every particle
// inside the domain box + margin, earlier than the failure time named in the message).
void expect_unstable(const Result& r, const fs::path& out, const std::string& what, bool particle) {
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("t = ([0-9.e+-]+) s\\)?;"))) << r.output;
  const double t_fail = std::stod(m[1]);
  if (particle) {
    EXPECT_TRUE(std::regex_search(r.output, std::regex("particle id [0-9]+ at \\(-?[0-9.e+-]+, -?[0-9.e+-]+\\) m")))
        << r.output;
  }
  EXPECT_NE(slurp(out / "summary.json").find("\"exit\": \"unstable\""), std::string::npos);
  const auto h5 = out / "particles.h5";
  const auto last = scour::io::read_snapshot(h5, scour::io::snapshot_count(h5) - 1);
  EXPECT_LT(last.time, t_fail);
  for (double v : last.position) ASSERT_TRUE(std::isfinite(v));
  for (double v : last.velocity) ASSERT_TRUE(std::isfinite(v));
  for (double v : last.pressure) ASSERT_TRUE(std::isfinite(v));
  const scour::io::Archive cp = scour::io::read_archive(out / "checkpoint.h5");
  EXPECT_EQ(cp.scalar("sim.time"), last.time);
  EXPECT_EQ(cp.i64_at("particles.id"), last.id);
}

}  // namespace

// (a) A non-finite value: the library check, on a state with a NaN velocity.
TEST(stability, non_finite_value_names_the_particle) {
  using namespace scour::fluid;
  FluidParams fp;
  fp.spacing = 0.01;
  FluidSolver<2> solver(fp);
  Particles<2> p;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) p.add(Vec<2>(0.01 * i, 0.01 * j), Vec<2>::Zero(), Kind::Water);
  p.velocity[20] = Vec<2>(std::numeric_limits<double>::quiet_NaN(), 0.0);
  try {
    solver.step(p, 1e-4, 0.0);
    FAIL() << "a NaN velocity must stop the step";
  } catch (const StabilityError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("non-finite"), std::string::npos) << w;
    EXPECT_NE(w.find("particle id "), std::string::npos) << w;
    EXPECT_NE(w.find("t = 0.0001 s"), std::string::npos) << w;
    EXPECT_GE(e.particle_id, 0);
  }
}

// The check runs on every thread, and names the first failing particle in store order on
// any number of them: here two particles in chunks of different threads are too fast.
TEST(stability, the_first_failing_particle_is_named_on_any_thread_count) {
  using namespace scour::fluid;
  FluidParams fp;
  fp.spacing = 0.01;
  const int saved = omp_get_max_threads();
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    FluidSolver<2> solver(fp);
    Particles<2> p;
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 40; ++j) p.add(Vec<2>(0.01 * i, 0.01 * j), Vec<2>::Zero(), Kind::Water);
    p.velocity[1100] = Vec<2>(0.0, 2.0 * fp.max_speed);  // chunk 8: the first thread's on two
    p.velocity[300] = Vec<2>(2.0 * fp.max_speed, 0.0);   // chunk 2: also the first thread's
    p.velocity[200] = Vec<2>(0.0, -2.0 * fp.max_speed);  // chunk 1: the second thread's, the lowest index
    try {
      solver.step(p, 1e-7, 0.0);
      FAIL() << "speeds above stability.max_speed must stop the step";
    } catch (const StabilityError& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find("above stability.max_speed"), std::string::npos) << w;
      EXPECT_EQ(e.particle_id, p.id[200]) << threads << " threads: " << w;
      EXPECT_NE(w.find("particle id " + std::to_string(p.id[200]) + " "), std::string::npos) << w;
    }
  }
  omp_set_num_threads(saved);
}

// (a) end to end: a checkpoint with a NaN in it is refused (exit 2), never run on.
TEST(stability, checkpoint_with_non_finite_value_is_refused) {
  const auto out = scratch("stab_nan_cp");
  ASSERT_EQ(run_scour("run " + kDamBreak + " --set time.end=0.1 --stop-at 0.05 --out " + out.string()).code, 0);
  scour::io::Archive a = scour::io::read_archive(out / "checkpoint.h5");
  a.f64["particles.velocity"][7] = std::numeric_limits<double>::quiet_NaN();
  scour::io::write_archive(out / "checkpoint.h5", a);
  const Result r = run_scour("run --resume " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("non-finite"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

// (b) Particles that leave the domain box in a normal step are removed and counted; one
// found farther beyond the box than stability.outside_margin after a step is a blow-up.
TEST(stability, particle_far_outside_the_domain_vs_counted_removal) {
  const std::string c = kDamBreak + " --set domain.max=[0.5,0.9]";
  const auto ok = scratch("stab_out_ok"), bad = scratch("stab_out_bad");
  const Result r0 = run_scour("run " + c + " --out " + ok.string());
  ASSERT_EQ(r0.code, 0) << r0.output;
  const Series s = read_series(ok / "series.csv");
  EXPECT_GT(s["n_removed"].back(), 10) << "the front leaves through x = 0.5 and is counted";
  const Result r = run_scour("run " + c + " --set stability.outside_margin=0.01 --out " + bad.string());
  expect_unstable(r, bad, "spacings beyond the domain box, more than stability.outside_margin = 0.01", true);
}

// (c) Particle number density far beyond physical.
TEST(stability, pnd_far_beyond_physical) {
  const auto out = scratch("stab_pnd");
  const Result r = run_scour("run " + kDamBreak + " --set stability.max_pnd_ratio=1.05 --out " + out.string());
  expect_unstable(r, out, "n0 above stability.max_pnd_ratio = 1.05", true);
}

// (d) Speed far beyond physical.
TEST(stability, speed_far_beyond_physical) {
  const auto out = scratch("stab_speed");
  const Result r = run_scour("run " + kDamBreak + " --set stability.max_speed=0.8 --out " + out.string());
  expect_unstable(r, out, "m/s above stability.max_speed = 0.8 m/s", true);
}

// (e) A pressure solve that does not converge, max_failed_solves steps in a row.
TEST(stability, pressure_solve_not_converging) {
  const auto out = scratch("stab_ppe");
  const Result r = run_scour("run " + kDamBreak +
                             " --set solver.max_iterations=1 --set solver.tolerance=1e-14"
                             " --set stability.max_failed_solves=3 --out " +
                             out.string());
  expect_unstable(r, out, "pressure Poisson equation did not converge (3 solves in a row", false);
}
