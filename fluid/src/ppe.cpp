#include "scour/fluid/ppe.hpp"

#include "scour/fluid/laplacian_models.hpp"

#include "scour/fluid/kernel.hpp"
#include "pair_batch.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

namespace scour::fluid {

namespace {
// Replaces unknown k's row and column by the identity row (p_k = 0), keeping symmetry.
void pin_unknown(SparseMatrix& A, Eigen::VectorXd& b, int k) {
  int* outer = A.outerIndexPtr();
  int* inner = A.innerIndexPtr();
  double* val = A.valuePtr();
  for (int s = outer[k]; s < outer[k + 1]; ++s) {
    const int r = inner[s];
    if (r == k) {
      val[s] = 1.0;
      continue;
    }
    val[s] = 0.0;
    int* first = inner + outer[r];
    int* last = inner + outer[r + 1];
    int* it = std::lower_bound(first, last, k);
    if (it != last && *it == k) val[it - inner] = 0.0;
  }
  b[k] = 0.0;
}
}  // namespace

template <int D>
void assemble_ppe(std::span<const Vec<D>> x, const NeighbourList& nl,
                  std::span<const std::uint8_t> unknown, std::span<const std::uint8_t> dirichlet,
                  std::span<const double> density, std::span<const double> pnd_star,
                  std::span<const double> divergence, const PpeInput& in, PpeSystem& sys) {
  const std::size_t np = x.size();
  sys.unknown_of.assign(np, -1);
  sys.particle_of.clear();
  for (std::size_t i = 0; i < np; ++i)
    if (unknown[i]) {
      sys.unknown_of[i] = static_cast<int>(sys.particle_of.size());
      sys.particle_of.push_back(static_cast<int>(i));
    }
  const int n = static_cast<int>(sys.particle_of.size());

  // Row k of A holds the unknown neighbours of particle_of[k] inside r_e (the list also holds
  // the skin) and the diagonal. Neighbour rows are sorted and unknown indices grow with
  // particle indices, so columns come sorted. The rows are written into scratch space, each
  // at a bound on its length (its list row plus the diagonal), then copied into place once
  // the counts are known. (Before: a counting pass over every list entry, a distance each,
  // then the fill in place: 4.9 % of the 5 mm dam break's instructions for the count.)
  sys.row_nnz_.resize(static_cast<std::size_t>(n) + 1);
  sys.row_bound_.resize(static_cast<std::size_t>(n) + 1);
  sys.row_bound_[0] = 0;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(sys.particle_of[static_cast<std::size_t>(k)]);
    sys.row_bound_[static_cast<std::size_t>(k) + 1] =
        sys.row_bound_[static_cast<std::size_t>(k)] + (nl.offset[i + 1] - nl.offset[i]) + 1;
  }
  const auto bound = static_cast<std::size_t>(sys.row_bound_[static_cast<std::size_t>(n)]);
  if (sys.inner_scratch_.size() < bound) {
    sys.inner_scratch_.resize(bound);
    sys.val_scratch_.resize(bound);
  }
  sys.b.resize(n);
  if (sys.x.size() != n) sys.x.setZero(n);
  sys.anchored_.assign(static_cast<std::size_t>(n), 0);
  int* const inner_s = sys.inner_scratch_.data();
  double* const val_s = sys.val_scratch_.data();

  const LaplacianModel& model = laplacian_model(in.laplacian);
  const double coef = model.coefficient(D, in.lambda, in.n0_lap, in.sum_r2w_hl);
#pragma omp parallel for schedule(static, kParticleChunk)
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(sys.particle_of[static_cast<std::size_t>(k)]);
    const int start = sys.row_bound_[static_cast<std::size_t>(k)];
    int w = start;
    int diag_at = -1;
    double diag = 0;
    // In batches (pair_batch.hpp): the unknown and Dirichlet neighbours inside r_e, their
    // weights, then the row in list order.
    auto keep = [&](int j) { return (unknown[j] | dirichlet[j]) != 0; };
    // The row's running values are copied into locals for each batch: written through the
    // captured references, the stores to inner and val (which may alias them) made the
    // compiler reload and store them on every entry.
    const int* const unknown_of = sys.unknown_of.data();
    const double* const known_p = in.dirichlet_pressure.empty() ? nullptr : in.dirichlet_pressure.data();
    bool anchored = false;
    double known = 0;  // Σ a_ij p_j over the Dirichlet neighbours with a pressure, moved to b
    batch::in_reach<D>(nl.of(i), x, x[i], in.re, kMinDistanceRatio * in.l0, model.hl_kernel, keep,
                       [&](const int* js, const double*, const double* ws, int m) {
                         double d = diag;
                         int pos = w, at = diag_at;
                         bool touches = false;
                         double kn = known;
                         for (int t = 0; t < m; ++t) {
                           const int j = js[t];
                           const double a = coef * ws[t];
                           d += a;
                           const int col = unknown_of[j];
                           if (col >= 0) {
                             if (at < 0 && j > static_cast<int>(i)) at = pos++;  // diagonal goes in order
                             inner_s[pos] = col;
                             val_s[pos] = -a;
                             ++pos;
                           } else {
                             touches = true;
                             if (known_p) kn += a * known_p[j];
                           }
                         }
                         diag = d;
                         known = kn;
                         w = pos;
                         diag_at = at;
                         anchored = anchored || touches;
                       });
    if (anchored) sys.anchored_[static_cast<std::size_t>(k)] = 1;
    if (diag_at < 0) diag_at = w++;
    diag += density[i] * in.compressibility / (in.dt * in.dt);
    inner_s[diag_at] = k;
    val_s[diag_at] = diag;
    sys.row_nnz_[static_cast<std::size_t>(k) + 1] = w - start;
    sys.b[k] = in.relaxation * density[i] / (in.dt * in.dt) * (pnd_star[i] - in.n0_source) / in.n0_source;
    if (!divergence.empty()) sys.b[k] -= density[i] / in.dt * divergence[i];
    if (!in.extra_source.empty()) sys.b[k] += in.extra_source[i];
    if (known_p) sys.b[k] += known;
  }
  sys.row_nnz_[0] = 0;
  for (int k = 0; k < n; ++k) sys.row_nnz_[static_cast<std::size_t>(k) + 1] += sys.row_nnz_[static_cast<std::size_t>(k)];
  const std::size_t nnz = static_cast<std::size_t>(sys.row_nnz_[static_cast<std::size_t>(n)]);
  sys.A.resize(n, n);
  sys.A.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* outer = sys.A.outerIndexPtr();
  int* inner = sys.A.innerIndexPtr();
  double* val = sys.A.valuePtr();
  std::copy(sys.row_nnz_.begin(), sys.row_nnz_.end(), outer);
#pragma omp parallel for schedule(static, kParticleChunk)
  for (int k = 0; k < n; ++k) {
    const int from = sys.row_bound_[static_cast<std::size_t>(k)], len = outer[k + 1] - outer[k];
    // One loop for both arrays (std::copy became two library calls a row, which cost more
    // than the copy at some 30 entries).
    const int* si = inner_s + from;
    const double* sv = val_s + from;
    int* di = inner + outer[k];
    double* dv = val + outer[k];
    for (int e = 0; e < len; ++e) {
      di[e] = si[e];
      dv[e] = sv[e];
    }
  }

  // Connected components of the unknowns; a component with no Dirichlet neighbour is singular
  // and gets its lowest unknown pinned to p = 0. anchored_ serves as the mark: 1 anchored
  // (touches a Dirichlet particle), 2 reached, 0 not yet. (A union-find over every entry,
  // two root searches per entry, was most of the assembly: 15 000 unknowns and 29 entries a
  // row in the seawall case. A breadth-first pass from every anchored row, which walks every
  // entry of nearly every row, was still 26 % of the 5 mm dam break's assembly.)
  //  1. One sweep from the last row to the first marks each row with a marked neighbour.
  //     In cell order the rows of cells go upwards, so the rows above a row come after it;
  //     under a free surface on top, the sweep finds a marked neighbour among a row's last
  //     entries and marks almost every row. Rows left unmarked, counted over whole runs in
  //     cell order: none in the 5 mm dam break to 0.4 s, 0.2 % in the seawall's first 0.5 s
  //     and the backfill's first 0.3 s. In slice order (across x, each slice reaching the
  //     surface) the pass cost the same a step on the 5 mm dam break: 0.21e6 instructions
  //     (callgrind, the function's own, cells over 0.1 s and slices over 0.4 s).
  //  2. Every row still unmarked that has a marked neighbour is marked and spread from,
  //     breadth-first. Only rows of anchored components are ever marked (a row is marked
  //     through a marked neighbour), and after this every row of such a component is: it
  //     holds a marked row, and on any of its paths from a marked row the first unmarked row
  //     is found by the scan or reached by a spread.
  //  3. The rows still unmarked are the components with no anchor; each is walked from its
  //     lowest row, which is pinned: the same rows as one breadth-first pass would pin.
  auto& queue = sys.queue_;
  auto& mark = sys.anchored_;
  queue.resize(static_cast<std::size_t>(n));
  for (int k = n - 1; k >= 0; --k) {
    if (mark[static_cast<std::size_t>(k)]) continue;
    for (int s = outer[k + 1] - 1; s >= outer[k]; --s)
      if (mark[static_cast<std::size_t>(inner[s])] && val[s] != 0.0) {
        mark[static_cast<std::size_t>(k)] = 2;
        break;
      }
  }
  // Steps 2 and 3 queue only rows unmarked after step 1, each once: the queue holds them.
  std::size_t head = 0, tail = 0;
  auto spread = [&]() {
    while (head < tail) {
      const int k = queue[head++];
      for (int s = outer[k]; s < outer[k + 1]; ++s) {
        const int j = inner[s];
        if (!mark[static_cast<std::size_t>(j)] && val[s] != 0.0) {
          mark[static_cast<std::size_t>(j)] = 2;
          queue[tail++] = j;
        }
      }
    }
  };
  for (int k = 0; k < n; ++k) {
    if (mark[static_cast<std::size_t>(k)]) continue;
    for (int s = outer[k]; s < outer[k + 1]; ++s)
      if (mark[static_cast<std::size_t>(inner[s])] && val[s] != 0.0) {
        mark[static_cast<std::size_t>(k)] = 2;
        queue[tail++] = k;
        spread();
        break;
      }
  }
  sys.pinned_clusters = 0;
  for (int k = 0; k < n; ++k) {
    if (mark[static_cast<std::size_t>(k)]) continue;
    mark[static_cast<std::size_t>(k)] = 2;
    queue[tail++] = k;
    spread();  // marks the rest of k's component before the row is pinned
    pin_unknown(sys.A, sys.b, k);
    ++sys.pinned_clusters;
  }
}

template void assemble_ppe<2>(std::span<const Vec<2>>, const NeighbourList&,
                              std::span<const std::uint8_t>, std::span<const std::uint8_t>,
                              std::span<const double>, std::span<const double>,
                              std::span<const double>, const PpeInput&,
                              PpeSystem&);
template void assemble_ppe<3>(std::span<const Vec<3>>, const NeighbourList&,
                              std::span<const std::uint8_t>, std::span<const std::uint8_t>,
                              std::span<const double>, std::span<const double>,
                              std::span<const double>, const PpeInput&,
                              PpeSystem&);

}  // namespace scour::fluid
