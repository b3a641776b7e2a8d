#pragma once
// Cell-linked list and the per-step neighbour list shared by every operator (DESIGN.md).
#include "scour/fluid/particles.hpp"

#include <array>
#include <span>
#include <vector>

namespace scour::fluid {

// Full (symmetric) neighbour list in compressed rows: the neighbours of i are
// index[offset[i] .. offset[i+1]), in increasing index order. Pairs are those closer than
// the cutoff when built.
struct NeighbourList {
  std::vector<int> offset;
  std::vector<int> index;
  std::span<const int> of(std::size_t i) const {
    return {index.data() + offset[i], static_cast<std::size_t>(offset[i + 1] - offset[i])};
  }
  std::size_t pairs() const { return index.size(); }
};

template <int D>
class NeighbourGrid {
 public:
  NeighbourGrid();
  // The 2D candidate scan runs four candidates at a time where the CPU has AVX2 (the default);
  // off, or in 3D, one at a time. The lists are the same either way (tests/unit/test_fluid_grid.cpp).
  void set_vector_scan(bool on);
  bool vector_scan() const { return vector_scan_; }
  // The axis the candidate scan runs along (the fastest of the cells' index; 0 = x, the
  // default). The lists do not depend on it, only the cost of sorting each row: the cells of
  // a run are consecutive, so with the store sorted across one axis (slice_order) runs along
  // another hand the sort rows that are already in order, run after run. Takes effect at the
  // next build.
  void set_run_axis(int axis);
  int run_axis() const { return run_axis_; }

  // Builds the list of all pairs (i, j), i != j, with |x_i - x_j| < cutoff. Particles with
  // skip[i] != 0 (when skip is not empty) get no neighbours and are nobody's neighbour;
  // particles with no_row[i] != 0 are others' neighbours but get an empty row themselves
  // (dummy walls: they only add to their neighbours' PND).
  // Positions outside [lo, hi] are clamped into the border cells (the stability guard
  // stops a run long before that matters).
  // With 0 < short_cutoff < cutoff it also builds short_list(): the pairs closer than
  // short_cutoff, in the same order (the operators of a smaller radius then scan a third of
  // the entries: r_e = 2.1 against 3.1 l0 plus the skin).
  void build(std::span<const Vec<D>> x, double cutoff, const Vec<D>& lo, const Vec<D>& hi,
             std::span<const std::uint8_t> skip = {}, std::span<const std::uint8_t> no_row = {},
             double short_cutoff = 0);

  const NeighbourList& list() const { return list_; }
  // The pairs closer than short_cutoff; the full list when the build had none.
  const NeighbourList& short_list() const { return has_short_ ? short_ : list_; }
  double cutoff() const { return cutoff_; }

  // Indices of the positions x ordered by the cell each lies in now, on this grid's cells
  // numbered with x fastest whatever the run axis (for cache-friendly reordering of the
  // store); ties keep index order. The positions, not
  // those of the last build: the list may be older than the step (FluidSolver reuses it).
  void cell_order(std::span<const Vec<D>> x, std::vector<int>& order) const;
  // Indices of the positions x ordered by slices `width` thick across `axis` (0 = x), the
  // slices counted from this grid's lower corner; ties keep index order. FluidSolver::store_order.
  void slice_order(std::span<const Vec<D>> x, int axis, double width, std::vector<int>& order) const;

 private:
  // The cell of x with axes[0] the fastest index (build's layout: axes_; cell_order's: x first).
  long cell_of(const Vec<D>& x, const std::array<int, D>& axes) const;
  static std::array<int, D> axes_from(int first);

  double cutoff_ = 0;
  Vec<D> lo_ = Vec<D>::Zero();
  Eigen::Matrix<long, D, 1> dims_ = Eigen::Matrix<long, D, 1>::Ones();  // cells along each axis
  int run_axis_ = 0;
  std::array<int, D> axes_ = axes_from(0);  // the last build's layout: axes_[0] fastest
  std::vector<long> cell_;        // cell of each particle
  mutable std::vector<long> order_key_;  // cell_order's and slice_order's keys (no allocation once sized)
  // order = 0 .. n-1 stably sorted by order_key_.
  void order_by_key(std::vector<int>& order) const;
  std::vector<int> cell_start_;   // counting-sort buckets (size cells + 1)
  std::vector<int> sorted_;       // particles by cell (in index order inside a cell)
  // Each cell's window (build): its particles and its two neighbours' along the run axis,
  // merged into index order, at [win_start_[c], win_start_[c + 1]), and their positions.
  std::vector<int> win_start_;
  std::vector<int> win_index_;  // tagged: 2 j (the scan sets bit 0 for the short list)
  std::vector<Vec<D>> win_x_;
  std::vector<int> count_, short_count_;  // neighbours per particle (within each cutoff)
  // Each thread's rows, written one after the other by the single pass over the candidates,
  // and where each row went (team, position in its arena and in its short arena).
  std::vector<std::vector<int>> arena_, short_arena_;
  struct RowAt {
    int team = 0;
    std::size_t at = 0, short_at = 0;
  };
  std::vector<RowAt> row_at_;
  NeighbourList list_, short_;
  bool has_short_ = false;
  bool vector_scan_ = false;
};

extern template class NeighbourGrid<2>;
extern template class NeighbourGrid<3>;

}  // namespace scour::fluid
