// scour command line (CONTRACT.md "Command line").
#include "ensemble.hpp"
#include "run.hpp"

#include "scour/io/snapshot.hpp"
#include "scour/scene/keys.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <limits>
#include <cstdio>
#include <sstream>
#include <iostream>

int main(int argc, char** argv) {
  using namespace scour;
  CLI::App cli{"scour: MPS free-surface flow over an erodible sand bed, with DEM grains"};
  cli.set_version_flag("--version", std::string("scour ") + SCOUR_VERSION);
  cli.require_subcommand(1);

  std::string case_file, out_dir, resume_dir;
  std::vector<std::string> sets;
  bool quiet = false;
  std::string threads_arg = "auto";

  CLI::App* run = cli.add_subcommand("run", "Run a case and write its output directory");
  run->add_option("case", case_file, "Case file (TOML)");
  run->add_option("--out", out_dir, "Output directory (default out/<case file stem>)");
  run->add_option("--set", sets, "Override a case key: --set time.end=0.5 (repeatable)");
  run->add_option("--threads", threads_arg,
                  "OpenMP threads: N, or auto (default): all cores, fewer while other processes use some")
      ->check([](const std::string& v) -> std::string {
        if (v == "auto") return "";
        try {
          std::size_t used = 0;
          const int n = std::stoi(v, &used);
          if (used == v.size() && n >= 1 && n <= 1024) return "";
        } catch (const std::exception&) {
        }
        return "expected auto or a whole number in [1, 1024], got '" + v + "'";
      });
  run->add_flag("--quiet", quiet, "No progress line");
  run->add_option("--resume", resume_dir, "Continue the run in DIR from its checkpoint.h5 (same directory, same case; --set may change time.end and output.* only)");
  double stop_at = std::numeric_limits<double>::infinity();
  run->add_option("--stop-at", stop_at, "Stop at this simulated time (s) with a checkpoint, to be continued with --resume");

  CLI::App* check = cli.add_subcommand("check", "Validate a case and print it resolved; run nothing");
  check->add_option("case", case_file, "Case file (TOML)")->required();
  check->add_option("--set", sets, "Override a case key (repeatable)");

  CLI::App* keys = cli.add_subcommand("keys", "Print the reference of every case key (Markdown)");

  CLI::App* ens = cli.add_subcommand("ensemble", "Run N seeded members of a case and their statistics");
  int members = 0, jobs = 0, member_threads = 0;
  std::string ens_resume;
  ens->add_option("case", case_file, "Case file (TOML)");
  ens->add_option("-n", members, "Members (seeds 1..N), at least 2");
  ens->add_option("--out", out_dir, "Ensemble directory (default out/<case file stem>_ensemble)");
  ens->add_option("--jobs", jobs, "Members run at once (default: one per core, at most N); each gets cores / jobs threads")
      ->check(CLI::Range(1, 1024));
  ens->add_option("--threads", member_threads, "OpenMP threads of each member (default: cores / jobs)")
      ->check(CLI::Range(1, 1024));
  ens->add_option("--set", sets, "Override a case key for every member (repeatable)");
  ens->add_flag("--quiet", quiet, "No progress line");
  ens->add_option("--resume", ens_resume,
                  "Finish the ensemble in DIR: finished members are kept, interrupted ones resume; with -n N, grow it to N members");

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : app::kBadInput;
  }

  if (keys->parsed()) {
    std::cout << "| key | type | unit | default | range / choices | meaning |\n|---|---|---|---|---|---|\n";
    for (const auto& k : scene::case_keys()) {
      std::string range(k.choices);
      const core::Range& kr = k.range;
      if (range.empty() && kr.bounded()) {
        std::ostringstream r;
        if (std::isfinite(kr.min)) r << (kr.min_open ? "> " : ">= ") << kr.min;
        if (std::isfinite(kr.min) && std::isfinite(kr.max)) r << ", ";
        if (std::isfinite(kr.max)) r << (kr.max_open ? "< " : "<= ") << kr.max;
        range = r.str();
      }
      std::string def(k.default_value.empty() ? "required" : k.default_value);
      std::cout << "| `" << k.key << "` | " << scene::to_string(k.type) << " | " << k.unit << " | " << def << " | "
                << range << " | " << k.description << " |\n";
    }
    return app::kOk;
  }
  const int threads = threads_arg == "auto" ? 0 : std::stoi(threads_arg);  // checked above
  try {
    std::vector<scene::Override> overrides;
    for (const auto& s : sets) overrides.push_back(scene::parse_override(s));
    if (ens->parsed()) {
      app::EnsembleOptions eo;
      eo.exe = std::filesystem::read_symlink("/proc/self/exe");
      eo.jobs = jobs;
      eo.threads = member_threads;
      eo.quiet = quiet;
      if (!ens_resume.empty()) {
        if (!case_file.empty() || !sets.empty() || !out_dir.empty()) {
          std::fprintf(stderr, "scour: error: ensemble --resume %s: takes no case file, --set or --out (it finishes DIR as it was started; -n N grows it to N members)\n",
                       ens_resume.c_str());
          return app::kBadInput;
        }
        eo.resume = true;
        eo.members = members;  // 0: as many as it was started with
        eo.out = ens_resume;
        return app::run_ensemble(eo);
      }
      if (case_file.empty() || members == 0) {
        std::fprintf(stderr, "scour: error: ensemble: a case file and -n N are required (scour ensemble CASE.toml -n N)\n");
        return app::kBadInput;
      }
      eo.case_file = case_file;
      eo.sets = overrides;
      eo.members = members;
      eo.out = out_dir.empty() ? std::filesystem::path("out") / (std::filesystem::path(case_file).stem().string() + "_ensemble")
                               : std::filesystem::path(out_dir);
      return app::run_ensemble(eo);
    }
    if (!resume_dir.empty()) {
      if (!case_file.empty()) {
        std::fprintf(stderr, "scour: error: --resume %s: takes no case file (the run continues DIR/case.toml)\n",
                     resume_dir.c_str());
        return app::kBadInput;
      }
      // A run may be continued to a later end time, and its output keys may change; the
      // physics may not (the continuation would be another run).
      for (const auto& o : overrides)
        if (o.key != "time.end" && o.key.rfind("output.", 0) != 0) {
          std::fprintf(stderr, "scour: error: --resume %s: --set %s: only time.end and output.* may change when a run is continued\n",
                       resume_dir.c_str(), o.key.c_str());
          return app::kBadInput;
        }
      if (!out_dir.empty()) {
        std::fprintf(stderr, "scour: error: --resume %s: takes no --out (the run continues in its own directory)\n",
                     resume_dir.c_str());
        return app::kBadInput;
      }
      const std::filesystem::path dir(resume_dir);
      const io::Archive state = app::load_checkpoint(dir);
      const scene::Case c = scene::load_case(dir / "case.toml", overrides);
      const double t_saved = state.scalar("sim.time");
      if (c.time_end < t_saved - 1e-12 * std::max(1.0, t_saved)) {
        std::fprintf(stderr, "scour: error: --resume %s: time.end = %g s is before the checkpoint's time %g s\n",
                     resume_dir.c_str(), c.time_end, t_saved);
        return app::kBadInput;
      }
      app::RunOptions opt;
      opt.out = dir;
      opt.quiet = quiet;
      // The results do not depend on the thread count: any --threads continues bit for bit.
      opt.threads = threads;
      opt.resume = &state;
      opt.stop_at = stop_at;
      opt.changed_on_resume = !overrides.empty();
      return app::run_case(c, opt);
    }
    if (case_file.empty()) {
      std::fprintf(stderr, "scour: error: run: a case file is required (scour run CASE.toml)\n");
      return app::kBadInput;
    }
    const scene::Case c = scene::load_case(case_file, overrides);
    if (check->parsed()) {
      std::cout << c.resolved_toml;
      return app::kOk;
    }
    app::RunOptions opt;
    opt.out = out_dir.empty() ? std::filesystem::path("out") / std::filesystem::path(case_file).stem() : std::filesystem::path(out_dir);
    opt.quiet = quiet;
    opt.threads = threads;
    opt.stop_at = stop_at;
    return app::run_case(c, opt);
  } catch (const scene::CaseError& e) {
    std::fprintf(stderr, "scour: error: %s\n", e.what());
    return app::kBadInput;
  } catch (const io::ArchiveError& e) {
    std::fprintf(stderr, "scour: error: --resume %s: checkpoint does not fit the case: %s\n", resume_dir.c_str(), e.what());
    return app::kBadInput;
  } catch (const io::IoError& e) {
    std::fprintf(stderr, "scour: I/O error: %s\n", e.what());
    return app::kIoFailure;
  }
}
