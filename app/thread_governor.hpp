#pragma once
// Adapts the OpenMP thread count to what the machine has free (`--threads auto`, the default).
//
// Why: every OpenMP loop ends in a barrier, and a step has ~150 of them (most in the pressure
// solve). When another process takes a core, the thread that lost its core holds up every
// barrier for a scheduler time slice, and a two-thread run became 2.6-8 times slower than the
// same run on one thread (docs/performance.md). The results do not depend on the thread
// count (tests/unit/test_restart.cpp), so the count may change during a run.
//
// How: every `interval` seconds of wall time, the CPU time the other processes used on the
// machine (/proc/stat busy time minus this process's /proc/self/stat time) gives the cores
// they occupy; the run then uses the cores left, with hysteresis so that it does not flap.
// Where /proc is missing the count stays fixed.
#include <chrono>
#include <functional>
#include <optional>

namespace scour::app {

// CPU time counters at one instant (seconds): the machine's busy time over all cores and this
// process's own (user + system, all threads).
struct CpuSample {
  double machine_busy = 0;
  double own = 0;
};

// Reads /proc/stat and /proc/self/stat; nullopt where they cannot be read.
std::optional<CpuSample> read_cpu_sample();

// The thread count for the next interval, from the cores the other processes used during the
// last one (`others`, in cores), the current count and the most allowed (`cores`). Fewer
// threads when the others leave less than the current count free (by a margin of 0.25 core);
// more only when they leave the extra cores clearly free (0.15 core margin).
int choose_threads(int current, int cores, double others);

class ThreadGovernor {
 public:
  using Clock = std::chrono::steady_clock;
  using Sampler = std::function<std::optional<CpuSample>()>;
  // adaptive = false: `cores` threads throughout (an explicit --threads N).
  ThreadGovernor(int cores, bool adaptive, double interval_s = 2.0, Sampler sampler = read_cpu_sample);

  // Cheap; call once a step. Re-evaluates when `interval` has passed since the last check.
  void poll(Clock::time_point now = Clock::now());

  int threads() const { return threads_; }
  int max_threads() const { return cores_; }
  bool adaptive() const { return adaptive_; }
  int changes() const { return changes_; }
  // Time-weighted mean thread count since construction.
  double mean_threads(Clock::time_point now = Clock::now()) const;

 private:
  void set(int n, Clock::time_point now);

  int cores_;
  bool adaptive_;
  std::chrono::duration<double> interval_;
  Sampler sampler_;
  int threads_;
  int changes_ = 0;
  Clock::time_point start_, last_check_, last_change_;
  double thread_seconds_ = 0;  // ∑ threads × wall time before last_change_
  std::optional<CpuSample> last_sample_;
};

}  // namespace scour::app
