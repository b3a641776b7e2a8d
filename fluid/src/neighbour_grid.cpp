#include "scour/fluid/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace scour::fluid {

template <int D>
long NeighbourGrid<D>::cell_of(const Vec<D>& x) const {
  long c = 0;
  for (int a = D - 1; a >= 0; --a) {
    long k = static_cast<long>(std::floor((x[a] - lo_[a]) / cutoff_));
    k = std::clamp(k, 0L, dims_[a] - 1);
    c = c * dims_[a] + k;
  }
  return c;
}

template <int D>
void NeighbourGrid<D>::build(std::span<const Vec<D>> x, double cutoff, const Vec<D>& lo,
                             const Vec<D>& hi, std::span<const std::uint8_t> skip,
                             std::span<const std::uint8_t> no_row) {
  if (!(cutoff > 0)) throw std::invalid_argument("neighbour grid: cutoff must be positive");
  cutoff_ = cutoff;
  lo_ = lo;
  long cells = 1;
  for (int a = 0; a < D; ++a) {
    dims_[a] = std::max(1L, static_cast<long>(std::floor((hi[a] - lo[a]) / cutoff)) + 1);
    cells *= dims_[a];
  }
  if (cells > (1L << 31)) throw std::invalid_argument("neighbour grid: domain too large for the cutoff");

  const std::size_t n = x.size();
  const bool use_skip = !skip.empty();
  const bool use_no_row = !no_row.empty();
  auto rowless = [&](std::size_t i) { return (use_skip && skip[i]) || (use_no_row && no_row[i]); };
  cell_.resize(n);
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    cell_[i] = cell_of(x[i]);
    if (!use_skip || !skip[i]) ++cell_start_[cell_[i] + 1];
  }
  for (long c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(static_cast<std::size_t>(cell_start_[cells]));
  {
    // Stable fill: particles of a cell keep increasing index order.
    std::vector<int>& fill = count_;
    fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (!use_skip || !skip[i]) sorted_[fill[cell_[i]]++] = static_cast<int>(i);
  }

  const double c2 = cutoff * cutoff;
  // Visits every particle j in the 3^D cells around particle i.
  auto for_each_candidate = [&](std::size_t i, auto&& fn) {
    const long ci = cell_[i];
    Eigen::Matrix<long, D, 1> k;
    long rest = ci;
    for (int a = 0; a < D; ++a) {
      k[a] = rest % dims_[a];
      rest /= dims_[a];
    }
    Eigen::Matrix<long, D, 1> lo_k, hi_k;
    for (int a = 0; a < D; ++a) {
      lo_k[a] = std::max(0L, k[a] - 1);
      hi_k[a] = std::min(dims_[a] - 1, k[a] + 1);
    }
    auto scan_cell = [&](long c) {
      for (int s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
        const int j = sorted_[s];
        if (static_cast<std::size_t>(j) == i) continue;
        if ((x[j] - x[i]).squaredNorm() < c2) fn(j);
      }
    };
    if constexpr (D == 2) {
      for (long b = lo_k[1]; b <= hi_k[1]; ++b)
        for (long a = lo_k[0]; a <= hi_k[0]; ++a) scan_cell(b * dims_[0] + a);
    } else {
      for (long d = lo_k[2]; d <= hi_k[2]; ++d)
        for (long b = lo_k[1]; b <= hi_k[1]; ++b)
          for (long a = lo_k[0]; a <= hi_k[0]; ++a) scan_cell((d * dims_[1] + b) * dims_[0] + a);
    }
  };

  count_.assign(n, 0);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(n); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (rowless(i)) continue;
    int m = 0;
    for_each_candidate(i, [&](int) { ++m; });
    count_[i] = m;
  }
  list_.offset.resize(n + 1);
  list_.offset[0] = 0;
  for (std::size_t i = 0; i < n; ++i) list_.offset[i + 1] = list_.offset[i] + count_[i];
  list_.index.resize(static_cast<std::size_t>(list_.offset[n]));
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(n); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (rowless(i)) continue;
    int w = list_.offset[i];
    for_each_candidate(i, [&](int j) { list_.index[w++] = j; });
    // Sorted rows: the PPE matrix then needs no per-row sort, and memory is walked forward.
    // Insertion sort: the store is kept in cell order (cell_order), and the cells are scanned
    // in increasing index, so a row comes out nearly sorted and this is about one pass
    // (std::sort took 2.7 % of a 5 mm dam-break run in perf).
    int* const row = list_.index.data() + list_.offset[i];
    const int len = w - list_.offset[i];
    for (int a = 1; a < len; ++a) {
      const int v = row[a];
      int b = a;
      for (; b > 0 && row[b - 1] > v; --b) row[b] = row[b - 1];
      row[b] = v;
    }
  }
}

template <int D>
void NeighbourGrid<D>::cell_order(std::vector<int>& order) const {
  const std::size_t n = cell_.size();
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cell_[a] < cell_[b]; });
}

template class NeighbourGrid<2>;
template class NeighbourGrid<3>;

}  // namespace scour::fluid
