// scour ensemble (docs/user-guide.md, "Ensembles"): seeded members (case.seed,
// particles.jitter) that are bit-identical for one seed and differ between seeds; statistics
// equal to a direct computation from the members' own series; an ensemble killed part-way
// and resumed ends with the statistics of one that ran through; a member that fails is
// excluded and named; bad input exits 2 before any member starts.
#include "../support/run_scour.hpp"

#include "ensemble_stats.hpp"
#include "scour/io/archive.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <thread>

using namespace scour::testing;

namespace {

// A dam break at a coarse spacing: a member runs in about a second.
const std::string kCase = case_file("dam_break_erodible.toml").string() +
                          " --set particles.spacing=0.02 --set time.end=0.3 --set output.snapshot_interval=0.1";

std::vector<double> positions(const fs::path& run) {
  return scour::io::read_archive(run / "checkpoint.h5").f64_at("particles.position");
}

// Student's t, two-sided 95 %, from printed tables (not from the code under test).
double t_table(int dof) {
  switch (dof) {
    case 1: return 12.7062;
    case 2: return 4.30265;
    case 3: return 3.18245;
    case 10: return 2.22814;
    case 30: return 2.04227;
  }
  return NAN;
}

// ensemble.csv against the statistics of the members' series.csv computed here, column by
// column and row by row (the files hold 9 significant digits).
void expect_statistics_of(const fs::path& ens, const std::vector<std::string>& members) {
  const Series e = read_series(ens / "ensemble.csv");
  std::vector<Series> m;
  for (const auto& name : members) m.push_back(read_series(ens / "members" / name / "series.csv"));
  const double n = static_cast<double>(m.size());
  ASSERT_GT(e.rows(), 3u);
  ASSERT_EQ(e.rows(), m[0].rows());
  for (const auto& c : m[0].names) {
    if (c == "time") continue;
    for (std::size_t r = 0; r < e.rows(); ++r) {
      double sum = 0, lo = INFINITY, hi = -INFINITY;
      for (const auto& s : m) sum += s[c][r], lo = std::min(lo, s[c][r]), hi = std::max(hi, s[c][r]);
      const double mean = sum / n;
      double ss = 0;
      for (const auto& s : m) ss += (s[c][r] - mean) * (s[c][r] - mean);
      const double sd = std::sqrt(ss / (n - 1));
      const double half = t_table(static_cast<int>(n) - 1) * sd / std::sqrt(n);
      const double tol = 1e-8 * (std::abs(mean) + sd) + 1e-12;
      ASSERT_NEAR(e[c + "_mean"][r], mean, tol) << c << " row " << r;
      ASSERT_NEAR(e[c + "_std"][r], sd, tol + 1e-5 * sd) << c << " row " << r;
      ASSERT_EQ(e[c + "_min"][r], lo) << c << " row " << r;
      ASSERT_EQ(e[c + "_max"][r], hi) << c << " row " << r;
      ASSERT_NEAR(e[c + "_ci95"][r], half, tol + 1e-5 * half) << c << " row " << r;
    }
  }
}

// ensemble.csv without its wall-clock columns.
std::vector<std::vector<double>> results_of(const fs::path& ens) {
  const Series e = read_series(ens / "ensemble.csv");
  std::vector<std::vector<double>> v;
  for (const auto& c : e.names)
    if (c.rfind("wall_s", 0) != 0) v.push_back(e[c]);
  return v;
}

// Starts `scour ARGS` as the leader of a process group of its own (so that the members it
// starts can be killed with it); returns its pid.
pid_t spawn_group(const std::string& args) {
  const std::string cmd = "exec " + std::string(SCOUR_EXE) + " " + args + " > /dev/null 2>&1";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

bool wait_for(const std::function<bool()>& ok) {
  for (int k = 0; k < 6000; ++k) {
    if (ok()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

}  // namespace

TEST(app_ensemble, t_quantiles_match_the_printed_tables) {
  for (int dof : {1, 2, 3, 10, 30}) EXPECT_NEAR(scour::app::t_quantile_975(dof), t_table(dof), 1e-4) << dof;
}

TEST(app_ensemble, statistics_of_four_samples) {
  const auto s = scour::app::stats_of({1.0, 2.0, 3.0, 6.0});
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(14.0 / 3.0));
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 6.0);
  EXPECT_NEAR(s.ci95, 3.18245 * std::sqrt(14.0 / 3.0) / 2.0, 1e-4);
  EXPECT_THROW(scour::app::stats_of({1.0}), std::invalid_argument);
}

TEST(app_ensemble, members_whose_times_differ_are_refused) {
  scour::io::Table a{{"time", "v"}, {{0.0, 1.0}, {0.1, 2.0}}}, b{{"time", "v"}, {{0.0, 3.0}, {0.2, 4.0}}};
  EXPECT_THROW(scour::app::reduce_tables({a, b}, {"001", "002"}, 1, true), std::runtime_error);
  scour::io::Table c{{"time", "v"}, {{0.0, 3.0}}};
  EXPECT_THROW(scour::app::reduce_tables({a, c}, {"001", "002"}, 1, true), std::runtime_error);
}

TEST(app_ensemble, one_seed_gives_the_same_bits_and_another_seed_differs) {
  const auto a = scratch("seed_a"), b = scratch("seed_b"), c = scratch("seed_c"), z = scratch("seed_zero");
  const std::string run = "run " + kCase + " --quiet --threads 1 --set time.end=0.1 --set particles.jitter=0.01";
  ASSERT_EQ(run_scour(run + " --set case.seed=1 --out " + a.string()).code, 0);
  ASSERT_EQ(run_scour(run + " --set case.seed=1 --out " + b.string()).code, 0);
  ASSERT_EQ(run_scour(run + " --set case.seed=2 --out " + c.string()).code, 0);
  ASSERT_EQ(run_scour("run " + kCase + " --quiet --threads 1 --set time.end=0.1 --out " + z.string()).code, 0);
  EXPECT_EQ(positions(a), positions(b));
  EXPECT_NE(positions(a), positions(c));
  EXPECT_NE(positions(a), positions(z));
  // The jitter moves the start by at most a hundredth of a spacing along each axis.
  const auto f0 = scour::io::read_snapshot(z / "particles.h5", 0), f1 = scour::io::read_snapshot(a / "particles.h5", 0);
  ASSERT_EQ(f0.id, f1.id);
  double most = 0;
  for (std::size_t i = 0; i < f0.position.size(); ++i) most = std::max(most, std::abs(f0.position[i] - f1.position[i]));
  EXPECT_GT(most, 0.0);
  EXPECT_LE(most, 0.01 * 0.02 + 1e-15);
}

TEST(app_ensemble, statistics_equal_a_direct_computation_from_the_members) {
  const auto e = scratch("ensemble_stats");
  const Result r = run_scour("ensemble " + kCase + " -n 3 --quiet --out " + e.string());
  ASSERT_EQ(r.code, 0) << r.output;
  expect_statistics_of(e, {"001", "002", "003"});
  // The bed profile's spread, and the summary's final values and members.
  const Series bed = read_series(e / "bed_ensemble.csv");
  EXPECT_GT(bed.rows(), 10u);
  EXPECT_EQ(bed.names[0], "time");
  EXPECT_EQ(bed.names[1], "x");
  EXPECT_EQ(bed.names[2], "z_bed_mean");
  const std::string summary = slurp(e / "summary.json");
  EXPECT_NE(summary.find("\"completed\": 3"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"scour_depth_max\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"excluded\": []"), std::string::npos) << summary;
  // The members differ: the perturbation is real.
  EXPECT_NE(slurp(e / "members/001/series.csv"), slurp(e / "members/002/series.csv"));
}

// --threads sets every member's thread count, whatever --jobs leaves per member.
TEST(app_ensemble, threads_option_sets_each_members_threads) {
  for (const int threads : {1, 3}) {
    const auto e = scratch("ensemble_threads_" + std::to_string(threads));
    const Result r = run_scour("ensemble " + kCase + " -n 2 --jobs 2 --quiet --threads " + std::to_string(threads) +
                               " --out " + e.string());
    ASSERT_EQ(r.code, 0) << r.output;
    for (const char* m : {"001", "002"}) {
      const std::string summary = slurp(e / "members" / m / "summary.json");
      EXPECT_NE(summary.find("\"threads\": " + std::to_string(threads) + ","), std::string::npos) << m << ": " << summary;
    }
  }
  EXPECT_EQ(run_scour("ensemble " + kCase + " -n 2 --threads 0 --quiet --out " + scratch("ensemble_threads_0").string()).code, 2);
}

TEST(app_ensemble, killed_ensemble_resumes_to_the_statistics_of_an_uninterrupted_one) {
  const auto a = scratch("ensemble_whole"), b = scratch("ensemble_killed");
  const std::string args = "ensemble " + kCase + " -n 3 --jobs 1 --quiet --set output.checkpoint_wall_interval=0";
  ASSERT_EQ(run_scour(args + " --out " + a.string()).code, 0);
  const pid_t pid = spawn_group(args + " --out " + b.string());
  // Killed (with its running member) once the second member has a checkpoint.
  ASSERT_TRUE(wait_for([&] { return fs::exists(b / "members/002/checkpoint.h5"); }));
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_FALSE(fs::exists(b / "ensemble.csv"));
  const Result r = run_scour("ensemble --resume " + b.string() + " --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(results_of(a), results_of(b));
  for (const char* m : {"001", "002", "003"}) EXPECT_EQ(positions(a / "members" / m), positions(b / "members" / m)) << m;
}

// --resume DIR -n N adds members N+1.. with their own seeds: a grown ensemble is the one that
// -n N would have run, and it cannot shrink.
TEST(app_ensemble, grown_ensemble_equals_one_started_with_that_many_members) {
  const auto a = scratch("ensemble_three"), b = scratch("ensemble_grown");
  const std::string args = "ensemble " + kCase + " --jobs 1 --quiet";
  ASSERT_EQ(run_scour(args + " -n 3 --out " + a.string()).code, 0);
  ASSERT_EQ(run_scour(args + " -n 2 --out " + b.string()).code, 0);
  const std::string before = slurp(b / "members/001/series.csv");
  const Result r = run_scour("ensemble --resume " + b.string() + " -n 3 --jobs 1 --quiet");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(slurp(b / "members/001/series.csv"), before);  // finished members are kept
  EXPECT_EQ(results_of(a), results_of(b));
  EXPECT_NE(slurp(b / "summary.json").find("\"completed\": 3"), std::string::npos);
  expect_statistics_of(b, {"001", "002", "003"});
  const Result shrink = run_scour("ensemble --resume " + b.string() + " -n 2 --quiet");
  EXPECT_EQ(shrink.code, 2) << shrink.output;
  EXPECT_NE(shrink.output.find("can grow, not shrink"), std::string::npos) << shrink.output;
  EXPECT_NE(slurp(b / "summary.json").find("\"completed\": 3"), std::string::npos);  // left as it was
}

TEST(app_ensemble, a_failing_member_is_excluded_and_named) {
  const auto e = scratch("ensemble_failing");
  const std::string args = "ensemble " + kCase + " -n 3 --jobs 1 --quiet";
  // Interrupted while member 001 runs (002 and 003 not started), then member 002's directory
  // holds a run of its case that goes unstable (a speed limit it exceeds); the resumed
  // ensemble resumes that run, which goes unstable again.
  const pid_t pid = spawn_group(args + " --out " + e.string());
  ASSERT_TRUE(wait_for([&] { return fs::exists(e / "members/001"); }));
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 130);
  ASSERT_FALSE(fs::exists(e / "members/002"));
  const Result u = run_scour("run " + (e / "case.toml").string() + " --quiet --threads 1 --set case.seed=2"
                             " --set particles.jitter=0.01 --set stability.max_speed=0.3 --out " + (e / "members/002").string());
  ASSERT_EQ(u.code, 3) << u.output;
  const Result r = run_scour("ensemble --resume " + e.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("member 002 (seed 2) unstable (exit 3)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("excluded from the statistics"), std::string::npos) << r.output;
  const std::string summary = slurp(e / "summary.json");
  EXPECT_NE(summary.find("\"completed\": 2"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"excluded\": [\"002\"]"), std::string::npos) << summary;
  EXPECT_NE(slurp(e / "members.csv").find("002,2,unstable,3,"), std::string::npos);
  expect_statistics_of(e, {"001", "003"});
}

TEST(app_ensemble, bad_input_exits_2_before_any_member_starts) {
  const auto e = scratch("ensemble_bad");
  const Result r = run_scour("ensemble " + kCase + " -n 3 --quiet --set fluid.density=-1 --out " + e.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("fluid.density"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(e));
  const Result one = run_scour("ensemble " + kCase + " -n 1 --quiet --out " + e.string());
  EXPECT_EQ(one.code, 2) << one.output;
  EXPECT_FALSE(fs::exists(e));
  const Result none = run_scour("ensemble --resume " + e.string());
  EXPECT_EQ(none.code, 2) << none.output;
  EXPECT_NE(none.output.find("not an ensemble directory"), std::string::npos) << none.output;
}
