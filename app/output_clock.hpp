#pragma once
// Output times of a run: k · interval for k = 1, 2, ..., the last one capped at the end time.
#include <algorithm>

namespace scour::app {

class OutputClock {
 public:
  OutputClock(double interval, double end, double eps) : interval_(interval), end_(end), eps_(eps) {}
  // The next output time.
  double next() const { return std::min(end_, static_cast<double>(k_) * interval_); }
  // True when t has reached the next output time; the clock then moves past t.
  bool due(double t) {
    if (t < next() - eps_) return false;
    while (static_cast<double>(k_) * interval_ <= t + eps_) ++k_;
    return true;
  }
  // Restart: the index k of the next output time.
  long index() const { return k_; }
  void set_index(long k) { k_ = k; }
  // The next output is the first k · interval after t (a clock whose interval changed).
  void set_after(double t) {
    k_ = 1;
    while (static_cast<double>(k_) * interval_ <= t + eps_) ++k_;
  }

 private:
  double interval_, end_, eps_;
  long k_ = 1;
};

}  // namespace scour::app
