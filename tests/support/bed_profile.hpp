// Bed-profile measures shared by the backfill tests (docs/coupling.md section 6): the final
// profile of a run's bed.csv and the steepest slope of a least-squares line through a few
// consecutive columns of it.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace scour::testing {

// bed.csv (time,x,z_bed,z_sand) as (x, z) rows per time, z the sand surface z_sand (or with
// sand = false the top of the bed particles, z_bed), each time's rows sorted by x.
inline std::map<double, std::vector<std::pair<double, double>>> profiles(const std::filesystem::path& file,
                                                                         bool sand = true) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header time,x,z_bed,z_sand
  std::map<double, std::vector<std::pair<double, double>>> by_time;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    double t, x, zb, zs;
    char c;
    if (s >> t >> c >> x >> c >> zb >> c >> zs) by_time[t].emplace_back(x, sand ? zs : zb);
  }
  for (auto& [t, p] : by_time) std::sort(p.begin(), p.end());
  return by_time;
}

// The final profile of bed.csv: the rows of its last time.
inline std::vector<std::pair<double, double>> last_profile(const std::filesystem::path& file, bool sand = true) {
  const auto by_time = profiles(file, sand);
  return by_time.empty() ? std::vector<std::pair<double, double>>{} : by_time.rbegin()->second;
}

// Steepest slope (degrees) of the least-squares line through `w` consecutive columns of the
// profile, over the windows whose columns all lie in [lo, hi]. One column of width l0 is the
// profile's resolution (a one-grain step between neighbours reads 45°), so the slope is that
// of a fit over several grains, as the heap's flanks are fitted (docs/dem.md §7).
inline double steepest_slope_deg(const std::vector<std::pair<double, double>>& p, double lo, double hi, std::size_t w) {
  double worst = 0;
  for (std::size_t a = 0; a + w <= p.size(); ++a) {
    if (p[a].first < lo || p[a + w - 1].first > hi) continue;
    double mx = 0, mz = 0;
    for (std::size_t k = a; k < a + w; ++k) mx += p[k].first, mz += p[k].second;
    mx /= static_cast<double>(w), mz /= static_cast<double>(w);
    double sxz = 0, sxx = 0;
    for (std::size_t k = a; k < a + w; ++k) {
      sxz += (p[k].first - mx) * (p[k].second - mz);
      sxx += (p[k].first - mx) * (p[k].first - mx);
    }
    worst = std::max(worst, std::atan(std::abs(sxz / sxx)) * 180.0 / std::numbers::pi);
  }
  return worst;
}

// The hole's area below the reference profile `ref` (the same columns, e.g. the first time's
// rows) over the columns with x in [lo, hi]: the sum of how far each column lies below its
// reference (columns above it count 0), times the column width.
inline double hole_area(const std::vector<std::pair<double, double>>& p, const std::vector<std::pair<double, double>>& ref,
                        double lo, double hi) {
  if (p.size() != ref.size() || p.size() < 2) return 0.0;
  const double dx = p[1].first - p[0].first;
  double a = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p[k].first >= lo && p[k].first <= hi) a += std::max(ref[k].second - p[k].second, 0.0);
  return a * dx;
}

// The hole's area (hole_area against the first time's profile, over x in [lo, hi]) through a
// run's bed.csv: its peak, when it peaked, and its value at the last time; refill() is the fall
// from the peak to the end as a fraction of the peak (scripts/hole_refill.py computes the same).
struct HoleRefill {
  double peak = 0, t_peak = 0, end = 0;
  std::size_t times = 0;  // snapshot times read
  double refill() const { return peak > 0 ? (peak - end) / peak : 0.0; }
};
inline HoleRefill hole_refill(const std::filesystem::path& bed_csv, double lo, double hi, bool sand = true) {
  const auto by_time = profiles(bed_csv, sand);
  HoleRefill h;
  h.times = by_time.size();
  if (by_time.empty()) return h;
  const auto& ref = by_time.begin()->second;
  for (const auto& [t, p] : by_time) {
    h.end = hole_area(p, ref, lo, hi);
    if (h.end > h.peak) h.peak = h.end, h.t_peak = t;
  }
  return h;
}

}  // namespace scour::testing
