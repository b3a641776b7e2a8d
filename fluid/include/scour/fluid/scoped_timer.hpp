#pragma once
// Adds the wall seconds of its scope to a counter: the phase timers of the step outlines
// (PhaseTimes, Simulation's erosion/dem/boundary seconds). A null counter times nothing.
#include <chrono>

namespace scour::fluid {

class ScopedTimer {
 public:
  explicit ScopedTimer(double& into) : into_(&into), t0_(Clock::now()) {}
  explicit ScopedTimer(double* into) : into_(into), t0_(Clock::now()) {}
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;
  ~ScopedTimer() {
    if (into_) *into_ += std::chrono::duration<double>(Clock::now() - t0_).count();
  }

 private:
  using Clock = std::chrono::steady_clock;
  double* into_;
  Clock::time_point t0_;
};

}  // namespace scour::fluid
