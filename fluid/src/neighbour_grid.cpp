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

// Bit 0 of each 32-bit lane, for the lanes set in a 4-bit mask.
struct LaneBits {
  alignas(16) int bits[16][4];
  constexpr LaneBits() : bits{} {
    for (int m = 0; m < 16; ++m)
      for (int lane = 0; lane < 4; ++lane) bits[m][lane] = (m >> lane) & 1;
  }
};
constexpr LaneBits kLaneBits{};

// The 2D candidate scan of one run of slots [s, hi), four candidates at a time: the squared
// distances as the scalar loop computes them (the same subtractions and products, and
// x^2 + y^2 added in one operation, which is exact-commutative), then the kept entries
// (tagged indices, 2 j, with bit 0 set for a pair inside the short cutoff: d^2 < s2) packed
// to the front of four lanes and stored at once (up to three slots past the row's end are
// written and later overwritten: the arenas hold four spare slots). Returns the first slot
// left for the scalar loop.
__attribute__((target("avx2,popcnt"))) int scan_run_avx2(const int* tagged, const double* sx, int s, int hi,
                                                          const double* xi, int self, double c2, double s2, int* row,
                                                          int& w) {
  const __m256d centre = _mm256_setr_pd(xi[0], xi[1], xi[0], xi[1]);
  const __m256d cut = _mm256_set1_pd(c2), short_cut = _mm256_set1_pd(s2);
  const __m128i me = _mm_set1_epi32(2 * self);
  int nw = w;
  for (; s + 4 <= hi; s += 4) {
    const __m256d a = _mm256_sub_pd(_mm256_loadu_pd(sx + 2 * s), centre);      // x0 y0 x1 y1
    const __m256d b = _mm256_sub_pd(_mm256_loadu_pd(sx + 2 * s + 4), centre);  // x2 y2 x3 y3
    const __m256d h = _mm256_hadd_pd(_mm256_mul_pd(a, a), _mm256_mul_pd(b, b));  // d0 d2 d1 d3
    const __m256d d2 = _mm256_permute4x64_pd(h, 0xD8);                            // d0 d1 d2 d3
    const __m128i j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(tagged + s));
    const int others = ~_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(j, me))) & 15;
    const int in = _mm256_movemask_pd(_mm256_cmp_pd(d2, cut, _CMP_LT_OQ)) & others;
    const int near = _mm256_movemask_pd(_mm256_cmp_pd(d2, short_cut, _CMP_LT_OQ));
    const __m128i jt = _mm_or_si128(j, _mm_load_si128(reinterpret_cast<const __m128i*>(kLaneBits.bits[near])));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(row + nw),
                     _mm_shuffle_epi8(jt, _mm_load_si128(reinterpret_cast<const __m128i*>(kLeftPack.control[in]))));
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
  // Tagged indices (2 j + bit) and windows (each particle in up to three) must fit an int.
  if (n > (1u << 29)) throw std::invalid_argument("neighbour grid: more than 2^29 particles");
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

  // Cells along axes_[0], axes_[1], ...
  Eigen::Matrix<long, D, 1> pd;
  for (int a = 0; a < D; ++a) pd[a] = dims_[axes_[static_cast<std::size_t>(a)]];

  // Windows: for every cell, its particles and those of its two neighbours along the run axis
  // (axes_[0], the fastest index), merged into index order, with their positions (contiguous
  // for the distance scans). A particle's candidates are the windows of its cell's 3^(D-1)
  // neighbours across the run axis, each scanned as one loop. Merged, a window is in index
  // order whatever the store's order; with the store sorted across an axis other than the
  // run axis (slice_order, or cell_order with runs along x) the windows of one particle also
  // follow each other in index order but for a few particles at their edges, so the row
  // comes out of the scan nearly sorted. (Before: runs of the three cells' slots as they lie,
  // which in slice order interleaved in index and left the row sort most of the grid's work.)
  win_start_.resize(static_cast<std::size_t>(cells) + 1);
  win_start_[0] = 0;
  const long lines = cells / pd[0];  // lines of cells along the run axis
  // Cell c = line pd[0] + k0: its window's cells are [first, last].
  auto window = [&](long c, long k0, long& first, long& last) {
    first = k0 > 0 ? c - 1 : c;
    last = k0 + 1 < pd[0] ? c + 1 : c;
  };
  for (long line = 0, c = 0; line < lines; ++line)
    for (long k0 = 0; k0 < pd[0]; ++k0, ++c) {
      long first, last;
      window(c, k0, first, last);
      win_start_[c + 1] = win_start_[c] + cell_start_[last + 1] - cell_start_[first];
    }
  win_index_.resize(static_cast<std::size_t>(win_start_[cells]));  // tagged below
  win_x_.resize(win_index_.size());
#pragma omp parallel for schedule(static, 4)
  for (long line = 0; line < lines; ++line)
    for (long k0 = 0; k0 < pd[0]; ++k0) {
      const long c = line * pd[0] + k0;
      long first, last;
      window(c, k0, first, last);
      int* out = win_index_.data() + win_start_[c];
      // Each cell's particles are in index order (the stable fill above): merge the first cell
      // with the next, then those two with the third. (Not std::merge: the second merge reads
      // its first input from the output range, which std::merge does not allow.)
      auto merge = [](const int* a, const int* a_end, const int* b, const int* b_end, int* o) {
        while (a != a_end && b != b_end) {
          const bool take_a = *a < *b;
          *o++ = take_a ? *a : *b;
          a += take_a;
          b += !take_a;
        }
        o = std::copy(a, a_end, o);
        std::copy(b, b_end, o);
      };
      auto slots = [&](long cell) { return sorted_.data() + cell_start_[cell]; };
      if (last == first) {
        std::copy(slots(first), slots(first + 1), out);
      } else if (last == first + 1) {
        merge(slots(first), slots(first + 1), slots(last), slots(last + 1), out);
      } else {
        // The first two into the window's tail (it has room for all three), then those with the
        // third into place: the writes never pass the tail's unread entries.
        int* tail = out + (cell_start_[last + 1] - cell_start_[last]);
        merge(slots(first), slots(first + 1), slots(first + 1), slots(last), tail);
        merge(tail, out + (win_start_[c + 1] - win_start_[c]), slots(last), slots(last + 1), out);
      }
      for (int s = win_start_[c]; s < win_start_[c + 1]; ++s) {
        const int j = win_index_[static_cast<std::size_t>(s)];
        win_x_[static_cast<std::size_t>(s)] = x[static_cast<std::size_t>(j)];
        win_index_[static_cast<std::size_t>(s)] = 2 * j;  // tagged (the scan sets bit 0)
      }
    }

  const double c2 = cutoff * cutoff;
  // A particle's cell, split into its coordinates along axes_[0], axes_[1], ...
  auto coords = [&](long ci) {
    Eigen::Matrix<long, D, 1> k;
    for (int a = 0; a < D; ++a) {
      k[a] = ci % pd[a];
      ci /= pd[a];
    }
    return k;
  };
  auto for_each_run = [&](const Eigen::Matrix<long, D, 1>& k, auto&& fn) {
    auto run = [&](long line) { fn(win_start_[line * pd[0] + k[0]], win_start_[line * pd[0] + k[0] + 1]); };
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
  // Insertion sort: the windows come in index order, one after the other (see above), so a
  // row comes out nearly sorted and this is about one pass (std::sort took 2.7 % of a 5 mm
  // dam-break run in perf). FluidSolver sets the run axis across the store's slices; along
  // them, the windows of one row would overlap in index (docs/performance.md, "Grid windows
  // across the slices").
  // An entry already in order is neither moved nor stored again (the common case: a store
  // the next entry's load then waits on cost more than the compare).
  auto sort_row = [](int* row, int len) {
    for (int a = 1; a < len; ++a) {
      const int v = row[a];
      if (row[a - 1] <= v) continue;
      int b = a;
      do {
        row[b] = row[b - 1];
        --b;
      } while (b > 0 && row[b - 1] > v);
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
    // The coordinates of the last cell seen (rows come in cell order: one division per cell).
    long last_cell = -1;
    Eigen::Matrix<long, D, 1> k = Eigen::Matrix<long, D, 1>::Zero();
    // Rows in cell order (sorted_), not store order: consecutive particles then scan the same
    // cells, which stay in the first-level cache whatever order the store is in (in slice
    // order, FluidSolver::store_order, consecutive particles sit in different cells). Where a
    // row is written does not change what it holds.
#pragma omp for schedule(static, kParticleChunk)
    for (std::ptrdiff_t ss = 0; ss < static_cast<std::ptrdiff_t>(sorted_.size()); ++ss) {
      const auto i = static_cast<std::size_t>(sorted_[static_cast<std::size_t>(ss)]);
      if (rowless(i)) continue;
      if (cell_[i] != last_cell) {
        last_cell = cell_[i];
        k = coords(last_cell);
      }
      std::size_t candidates = 0;
      for_each_run(k, [&](int lo, int hi) { candidates += static_cast<std::size_t>(hi - lo); });
      // Room for every candidate (grows only while the rows do; no allocation once sized).
      // (Four spare slots: the vector scan stores four lanes at a time.)
      if (arena.size() < used + candidates + 4) arena.resize(2 * (used + candidates) + 4);
      if (short_arena.size() < short_used + candidates + 4) short_arena.resize(2 * (short_used + candidates) + 4);
      int* row = arena.data() + used;
      int* short_row = short_arena.data() + short_used;  // written only with a short list
      const Vec<D> xi = x[i];
      const int self = static_cast<int>(i);
      int w = 0, ws = 0;
      // Each entry is written tagged (2 j, bit 0 set inside the short cutoff); as the indices
      // differ, sorting the tagged entries sorts the indices.
      for_each_run(k, [&](int lo, int hi) {
        int s = lo;
#ifdef SCOUR_GRID_HAVE_AVX2
        if constexpr (D == 2)
          if (vector_scan)
            s = scan_run_avx2(win_index_.data(), win_x_.data()->data(), lo, hi, xi.data(), self, c2, s2, row, w);
#endif
        for (; s < hi; ++s) {
          const int jt = win_index_[static_cast<std::size_t>(s)];
          const double d2 = (win_x_[static_cast<std::size_t>(s)] - xi).squaredNorm();
          row[w] = jt | static_cast<int>(d2 < s2);
          w += (d2 < c2) & (jt != 2 * self);
        }
      });
      sort_row(row, w);
      // The short row is the sorted long row filtered by the short cutoff (the scan's tag, its
      // distance that of the scan): already in order.
      if (has_short_)
        for (int e = 0; e < w; ++e) {
          const int jt = row[e];
          row[e] = jt >> 1;
          short_row[ws] = jt >> 1;
          ws += jt & 1;
        }
      else
        for (int e = 0; e < w; ++e) row[e] >>= 1;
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
  const std::array<int, D> x_first = axes_from(0);
  for (std::size_t i = 0; i < x.size(); ++i) order_key_[i] = cell_of(x[i], x_first);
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
