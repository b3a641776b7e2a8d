#pragma once
#include "scour/scene/case.hpp"

#include "scour/io/archive.hpp"

#include <filesystem>
#include <limits>
#include <string>

namespace scour::app {

class ThreadGovernor;

struct RunOptions {
  std::filesystem::path out;
  bool quiet = false;
  int threads = 0;  // 0: auto (ThreadGovernor: all cores, fewer while other processes use some)
  // Restart: the checkpoint to continue from (`out` is its directory, whose output is
  // appended to after the outputs the checkpoint counts); null for a fresh run.
  const io::Archive* resume = nullptr;
  // The resumed case differs from the checkpoint's in time.end or output keys (--resume with
  // --set): the output clocks whose intervals changed restart at the first multiple after the
  // checkpoint's time.
  bool changed_on_resume = false;
  // Stop (exit 0, summary exit "stopped", checkpoint written) at the first step end at or
  // after this simulated time.
  double stop_at = std::numeric_limits<double>::infinity();
  // Set by run_case: polled once a step.
  ThreadGovernor* governor = nullptr;
};

// checkpoint.h5 layout version; a checkpoint of another version is refused (exit 2).
inline constexpr int kCheckpointVersion = 3;  // 2: dem state, bed slots; 3: dem pick positions, rejoin log

// Exit codes of CONTRACT.md.
enum Exit : int { kOk = 0, kBadInput = 2, kUnstable = 3, kIoFailure = 4, kInterrupted = 130 };

int run_case(const scene::Case& c, const RunOptions& opt);

// A wall-clock duration for a progress line: 42s, 3m05s, 2h10m; "--" when unknown.
std::string format_duration(double seconds);

// Reads DIR/checkpoint.h5 and checks it against DIR/case.toml (version, same case text);
// throws scene::CaseError with a one-line message when it cannot be resumed.
io::Archive load_checkpoint(const std::filesystem::path& dir);

}  // namespace scour::app
