#pragma once
// scour ensemble (docs/user-guide.md, "Ensembles"): N members of one case that differ only by
// the seeded perturbation of case.seed and particles.jitter (member k has seed k), run as
// concurrent child processes (`scour run`), each a normal run directory, then reduced into
// means, spreads and 95 % confidence intervals of the mean.
//
//   DIR/case.toml             the case every member runs (the user's --set applied)
//   DIR/members/NNN/          member NNN's run directory (seed NNN)
//   DIR/members/NNN.log       its stderr
//   DIR/members.csv           member, seed, state, exit code, wall seconds, message
//   DIR/ensemble.csv          every series column: mean, std, min, max, ci95 (half-width) at each time
//   DIR/bed_ensemble.csv      the bed profile's mean, std, min, max at each output time and column
//   DIR/summary.json          per-member final values and wall times; the final statistics
#include "ensemble_stats.hpp"

#include "scour/scene/case.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace scour::app {

// particles.jitter the ensemble uses when the case leaves it at 0 (× spacing).
inline constexpr double kEnsembleJitter = 0.01;

struct EnsembleOptions {
  std::filesystem::path case_file;  // empty with resume
  std::vector<scene::Override> sets;
  int members = 0;  // with resume: 0 keeps the count, more grows the ensemble
  std::filesystem::path out;
  int jobs = 0;     // 0: as many as the cores (at most the members)
  int threads = 0;  // each member's threads; 0: cores / jobs
  bool quiet = false;
  bool resume = false;  // finish the ensemble in `out`
  std::filesystem::path exe;  // the scour executable the members run
};

int run_ensemble(const EnsembleOptions& opt);

}  // namespace scour::app
