#include "ensemble_stats.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace scour::app {

double t_quantile_975(int dof) {
  if (dof < 1) throw std::invalid_argument("t quantile: degrees of freedom must be >= 1");
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), 0.975);
}

Stats stats_of(const std::vector<double>& v) {
  if (v.size() < 2) throw std::invalid_argument("statistics need at least two samples");
  const double n = static_cast<double>(v.size());
  Stats s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / n;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(ss / (n - 1));
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  s.ci95 = t_quantile_975(static_cast<int>(v.size()) - 1) * s.std / std::sqrt(n);
  return s;
}

io::Table reduce_tables(const std::vector<io::Table>& m, const std::vector<std::string>& names, std::size_t keys,
                        bool ci) {
  if (m.size() < 2) throw std::runtime_error("statistics need at least two members");
  const io::Table& first = m.front();
  io::Table out;
  for (std::size_t k = 0; k < keys; ++k) out.columns.push_back(first.columns[k]);
  for (std::size_t c = keys; c < first.columns.size(); ++c)
    for (const char* s : {"_mean", "_std", "_min", "_max", "_ci95"}) {
      if (!ci && std::string(s) == "_ci95") continue;
      out.columns.push_back(first.columns[c] + s);
    }
  for (std::size_t j = 1; j < m.size(); ++j) {
    if (m[j].columns != first.columns)
      throw std::runtime_error("member " + names[j] + " has other columns than member " + names[0]);
    if (m[j].rows.size() != first.rows.size())
      throw std::runtime_error("member " + names[j] + " has " + std::to_string(m[j].rows.size()) + " rows, member " +
                               names[0] + " " + std::to_string(first.rows.size()));
  }
  std::vector<double> sample(m.size());
  for (std::size_t r = 0; r < first.rows.size(); ++r) {
    std::vector<double> row;
    for (std::size_t k = 0; k < keys; ++k) {
      const double a = first.rows[r][k];
      for (std::size_t j = 1; j < m.size(); ++j)
        if (std::abs(m[j].rows[r][k] - a) > 1e-6 * std::max(1.0, std::abs(a)))
          throw std::runtime_error("member " + names[j] + " row " + std::to_string(r + 1) + ": " + first.columns[k] +
                                   " = " + std::to_string(m[j].rows[r][k]) + ", member " + names[0] + " has " +
                                   std::to_string(a));
      row.push_back(a);
    }
    for (std::size_t c = keys; c < first.columns.size(); ++c) {
      for (std::size_t j = 0; j < m.size(); ++j) sample[j] = m[j].rows[r][c];
      const Stats s = stats_of(sample);
      row.insert(row.end(), {s.mean, s.std, s.min, s.max});
      if (ci) row.push_back(s.ci95);
    }
    out.rows.push_back(std::move(row));
  }
  return out;
}

}  // namespace scour::app
