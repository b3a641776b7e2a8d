#pragma once
// The statistics of an ensemble (scour ensemble): pure functions on the members' tables.
#include "scour/io/series.hpp"

#include <string>
#include <vector>

namespace scour::app {

// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom (dof >= 1).
double t_quantile_975(int dof);

// Statistics across samples: mean, sample standard deviation, extremes and the half-width
// of the 95 % confidence interval of the mean, ci95 = t_{0.975, n-1} s / √n. n >= 2.
struct Stats {
  double mean = 0, std = 0, min = 0, max = 0, ci95 = 0;
};
Stats stats_of(const std::vector<double>& samples);

// Reduces member tables of the same columns and times into one table: `keys` leading columns
// are taken from the first member and must agree across members (time; x for the bed), every
// other column c becomes c_mean, c_std, c_min, c_max (and c_ci95 with `ci`).
// Throws std::runtime_error naming the member and row where the tables do not line up.
io::Table reduce_tables(const std::vector<io::Table>& members, const std::vector<std::string>& names,
                        std::size_t keys, bool ci);

}  // namespace scour::app
