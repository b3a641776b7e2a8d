#include "scour/fluid/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>
#include <stdexcept>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#define SCOUR_GRID_HAVE_AVX2 1
#endif

namespace scour::fluid {

namespace {
#ifdef SCOUR_GRID_HAVE_AVX2
// pshufb controls that move the 32-bit lanes whose bit is set in the 4-bit mask to the front,
// in order (the rest of the register is don't-care).
struct LeftPack {
  alignas(16) unsigned char control[16][16];
  constexpr LeftPack() : control{} {
    for (int m = 0; m < 16; ++m) {
      int out = 0;
      for (int lane = 0; lane < 4; ++lane)
        if (m & (1 << lane)) {
          for (int b = 0; b < 4; ++b) control[m][4 * out + b] = static_cast<unsigned char>(4 * lane + b);
          ++out;
        }
      for (; out < 4; ++out)
        for (int b = 0; b < 4; ++b) control[m][4 * out + b] = 0x80;
    }
  }
};
constexpr LeftPack kLeftPack{};

// The 2D candidate scan of one run of slots [s, hi), four candidates at a time: the squared
// distances as the scalar loop computes them (the same subtractions and products, and
// x^2 + y^2 added in one operation, which is exact-commutative), then the kept indices
// packed to the front of four lanes and stored at once (up to three slots past the row's end
// are written and later overwritten: the arenas hold four spare slots). Returns
// the first slot left for the scalar loop.
__attribute__((target("avx2,popcnt"))) int scan_run_avx2(const int* sorted, const double* sx, int s, int hi,
                                                          const double* xi, int self, double c2, int* row, int& w) {
  const __m256d centre = _mm256_setr_pd(xi[0], xi[1], xi[0], xi[1]);
  const __m256d cut = _mm256_set1_pd(c2);
  const __m128i me = _mm_set1_epi32(self);
  int nw = w;
  for (; s + 4 <= hi; s += 4) {
    const __m256d a = _mm256_sub_pd(_mm256_loadu_pd(sx + 2 * s), centre);      // x0 y0 x1 y1
    const __m256d b = _mm256_sub_pd(_mm256_loadu_pd(sx + 2 * s + 4), centre);  // x2 y2 x3 y3
    const __m256d h = _mm256_hadd_pd(_mm256_mul_pd(a, a), _mm256_mul_pd(b, b));  // d0 d2 d1 d3
    const __m256d d2 = _mm256_permute4x64_pd(h, 0xD8);                            // d0 d1 d2 d3
    const __m128i j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sorted + s));
    const int others = ~_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(j, me))) & 15;
    const int in = _mm256_movemask_pd(_mm256_cmp_pd(d2, cut, _CMP_LT_OQ)) & others;
    _mm_storeu_si128(reinterpret_cast<__m128i*>(row + nw),
                     _mm_shuffle_epi8(j, _mm_load_si128(reinterpret_cast<const __m128i*>(kLeftPack.control[in]))));
    nw += __builtin_popcount(static_cast<unsigned>(in));
  }
  w = nw;
  return s;
}
#endif

bool cpu_has_avx2() {
#ifdef SCOUR_GRID_HAVE_AVX2
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
#else
  return false;
#endif
}
}  // namespace

template <int D>
NeighbourGrid<D>::NeighbourGrid() : vector_scan_(D == 2 && cpu_has_avx2()) {}

template <int D>
void NeighbourGrid<D>::set_vector_scan(bool on) {
  vector_scan_ = on && D == 2 && cpu_has_avx2();
}

template <int D>
void NeighbourGrid<D>::set_run_axis(int axis) {
  if (axis < 0 || axis >= D) throw std::invalid_argument("neighbour grid: run axis out of range");
  run_axis_ = axis;
}

template <int D>
std::array<int, D> NeighbourGrid<D>::axes_from(int first) {
  std::array<int, D> axes{};
  axes[0] = first;
  for (int a = 0, k = 1; a < D; ++a)
    if (a != first) axes[static_cast<std::size_t>(k++)] = a;
  return axes;
}

template <int D>
long NeighbourGrid<D>::cell_of(const Vec<D>& x, const std::array<int, D>& axes) const {
  long c = 0;
  for (int a = D - 1; a >= 0; --a) {
    const int ax = axes[static_cast<std::size_t>(a)];
    // Clamped in floating point, before the conversion (a NaN goes to cell 0, not to UB).
    const double f = std::floor((x[ax] - lo_[ax]) / cutoff_);
    const long k = f > 0 ? static_cast<long>(std::min(f, static_cast<double>(dims_[ax] - 1))) : 0L;
    c = c * dims_[ax] + k;
  }
  return c;
}

template <int D>
void NeighbourGrid<D>::build(std::span<const Vec<D>> x, double cutoff, const Vec<D>& lo,
                             const Vec<D>& hi, std::span<const std::uint8_t> skip,
                             std::span<const std::uint8_t> no_row, double short_cutoff) {
  if (!(cutoff > 0)) throw std::invalid_argument("neighbour grid: cutoff must be positive");
  cutoff_ = cutoff;
  lo_ = lo;
  axes_ = axes_from(run_axis_);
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
    cell_[i] = cell_of(x[i], axes_);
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

  sorted_x_.resize(sorted_.size());
  for (std::size_t s = 0; s < sorted_.size(); ++s) sorted_x_[s] = x[static_cast<std::size_t>(sorted_[s])];

  const double c2 = cutoff * cutoff;
  // The 3^D cells around particle i, as 3^(D-1) runs of consecutive slots of sorted_: the three
  // cells of one line along the run axis (axes_[0], the fastest index) are consecutive cell
  // indices, so their particles are consecutive in sorted_, and a run is scanned as one loop
  // over contiguous positions.
  Eigen::Matrix<long, D, 1> pd;  // cells along axes_[0], axes_[1], ...
  for (int a = 0; a < D; ++a) pd[a] = dims_[axes_[static_cast<std::size_t>(a)]];
  auto for_each_run = [&](std::size_t i, auto&& fn) {
    const long ci = cell_[i];
    Eigen::Matrix<long, D, 1> k;
    long rest = ci;
    for (int a = 0; a < D; ++a) {
      k[a] = rest % pd[a];
      rest /= pd[a];
    }
    const long a0 = std::max(0L, k[0] - 1), a1 = std::min(pd[0] - 1, k[0] + 1);
    auto run = [&](long line) { fn(cell_start_[line * pd[0] + a0], cell_start_[line * pd[0] + a1 + 1]); };
    if constexpr (D == 2) {
      for (long b = std::max(0L, k[1] - 1); b <= std::min(pd[1] - 1, k[1] + 1); ++b) run(b);
    } else {
      for (long d = std::max(0L, k[2] - 1); d <= std::min(pd[2] - 1, k[2] + 1); ++d)
        for (long b = std::max(0L, k[1] - 1); b <= std::min(pd[1] - 1, k[1] + 1); ++b) run(d * pd[1] + b);
    }
  };

  has_short_ = short_cutoff > 0 && short_cutoff < cutoff;
  const double s2 = has_short_ ? short_cutoff * short_cutoff : 0.0;
  count_.assign(n, 0);
  short_count_.assign(n, 0);
  row_at_.resize(n);
  // Sorted rows: the PPE matrix then needs no per-row sort, and memory is walked forward.
  // Insertion sort: with the store in cell order (cell_order) the cells are scanned in
  // increasing index, so a row comes out nearly sorted and this is about one pass (std::sort
  // took 2.7 % of a 5 mm dam-break run in perf). In slice order (slice_order) runs along the
  // slice axis would overlap in index and cost many moves; FluidSolver sets the run axis
  // across the slices, where each run holds the slices of one column of cells and only the
  // cells of a run interleave (docs/performance.md, "Grid runs across the slices").
  auto sort_row = [](int* row, int len) {
    for (int a = 1; a < len; ++a) {
      const int v = row[a];
      int b = a;
      for (; b > 0 && row[b - 1] > v; --b) row[b] = row[b - 1];
      row[b] = v;
    }
  };
  // One pass over the candidates: each thread writes its rows one after the other into its own
  // arena (the list's and the short list's), and the rows are copied into place once the
  // counts give the offsets. Every candidate is written and the write position moves on only
  // for a pair: no branch on the distance (a taken/not-taken pattern that mispredicted about
  // one candidate in three). The pairs keep the scan order, so the list is the same as a
  // pair-by-pair scan's. (Before: a counting pass over every candidate, then the fill.)
  const bool vector_scan = vector_scan_;
  const auto teams = static_cast<std::size_t>(omp_get_max_threads());
  if (arena_.size() < teams) arena_.resize(teams);
  if (short_arena_.size() < teams) short_arena_.resize(teams);
#pragma omp parallel
  {
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
    std::vector<int>& arena = arena_[tid];
    std::vector<int>& short_arena = short_arena_[tid];
    std::size_t used = 0, short_used = 0;
    // Rows in cell order (sorted_), not store order: consecutive particles then scan the same
    // cells, which stay in the first-level cache whatever order the store is in (in slice
    // order, FluidSolver::store_order, consecutive particles sit in different cells). Where a
    // row is written does not change what it holds.
#pragma omp for schedule(static, kParticleChunk)
    for (std::ptrdiff_t ss = 0; ss < static_cast<std::ptrdiff_t>(sorted_.size()); ++ss) {
      const auto i = static_cast<std::size_t>(sorted_[static_cast<std::size_t>(ss)]);
      if (rowless(i)) continue;
      std::size_t candidates = 0;
      for_each_run(i, [&](int lo, int hi) { candidates += static_cast<std::size_t>(hi - lo); });
      // Room for every candidate (grows only while the rows do; no allocation once sized).
      // (Four spare slots: the vector scan stores four lanes at a time.)
      if (arena.size() < used + candidates + 4) arena.resize(2 * (used + candidates) + 4);
      if (short_arena.size() < short_used + candidates + 4) short_arena.resize(2 * (short_used + candidates) + 4);
      int* row = arena.data() + used;
      int* short_row = short_arena.data() + short_used;  // written only with a short list
      const Vec<D> xi = x[i];
      const int self = static_cast<int>(i);
      int w = 0, ws = 0;
      for_each_run(i, [&](int lo, int hi) {
        int s = lo;
#ifdef SCOUR_GRID_HAVE_AVX2
        if constexpr (D == 2)
          if (vector_scan) s = scan_run_avx2(sorted_.data(), sorted_x_.data()->data(), lo, hi, xi.data(), self, c2, row, w);
#endif
        for (; s < hi; ++s) {
          const int j = sorted_[static_cast<std::size_t>(s)];
          const double d2 = (sorted_x_[static_cast<std::size_t>(s)] - xi).squaredNorm();
          row[w] = j;
          w += (d2 < c2) & (j != self);
        }
      });
      sort_row(row, w);
      // The short row is the sorted long row filtered by the short cutoff: already in order.
      // Its distances are those of the scan (the same subtractions and products).
      if (has_short_)
        for (int k = 0; k < w; ++k) {
          const int j = row[k];
          short_row[ws] = j;
          ws += (x[static_cast<std::size_t>(j)] - xi).squaredNorm() < s2;
        }
      count_[i] = w;
      short_count_[i] = has_short_ ? ws : 0;
      row_at_[i] = {static_cast<int>(tid), used, short_used};
      used += static_cast<std::size_t>(w);
      short_used += static_cast<std::size_t>(has_short_ ? ws : 0);
    }
  }
  auto offsets = [n](NeighbourList& l, const std::vector<int>& count) {
    l.offset.resize(n + 1);
    l.offset[0] = 0;
    for (std::size_t i = 0; i < n; ++i) l.offset[i + 1] = l.offset[i] + count[i];
    l.index.resize(static_cast<std::size_t>(l.offset[n]));
  };
  offsets(list_, count_);
  if (has_short_) offsets(short_, short_count_);
#pragma omp parallel for schedule(static, kParticleChunk)
  for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(n); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (count_[i] == 0 && short_count_[i] == 0) continue;
    const RowAt& at = row_at_[i];
    const int* src = arena_[static_cast<std::size_t>(at.team)].data() + at.at;
    std::copy(src, src + count_[i], list_.index.data() + list_.offset[i]);
    if (has_short_) {
      const int* ssrc = short_arena_[static_cast<std::size_t>(at.team)].data() + at.short_at;
      std::copy(ssrc, ssrc + short_count_[i], short_.index.data() + short_.offset[i]);
    }
  }
}

template <int D>
void NeighbourGrid<D>::order_by_key(std::vector<int>& order) const {
  order.resize(order_key_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return order_key_[a] < order_key_[b]; });
}

template <int D>
void NeighbourGrid<D>::cell_order(std::span<const Vec<D>> x, std::vector<int>& order) const {
  order_key_.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) order_key_[i] = cell_of(x[i], axes_from(0));
  order_by_key(order);
}

template <int D>
void NeighbourGrid<D>::slice_order(std::span<const Vec<D>> x, int axis, double width, std::vector<int>& order) const {
  if (!(width > 0)) throw std::invalid_argument("neighbour grid: slice width must be positive");
  if (axis < 0 || axis >= D) throw std::invalid_argument("neighbour grid: slice axis out of range");
  order_key_.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) order_key_[i] = static_cast<long>(std::floor((x[i][axis] - lo_[axis]) / width));
  order_by_key(order);
}

template class NeighbourGrid<2>;
template class NeighbourGrid<3>;

}  // namespace scour::fluid
