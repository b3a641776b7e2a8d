#pragma once
// Neighbour sums in batches (the operators, the PPE assembly).
//
// A row's loop over its neighbours did three things per pair: gather the neighbour, branch
// on the distance (the list holds the skin too, so about a third of the pairs are out of
// reach, in no pattern the predictor learns), and evaluate sqrt and a division one at a
// time. perf on a 5 mm dam break: the sqrt and the division were a third of
// particle_number_density's samples, the branch most of the rest. In batches of kSize pairs,
// the pairs in reach are first gathered into small arrays without a branch (the write
// position moves on only for a pair kept), then the distances and weights of the batch are
// computed in a loop the compiler vectorises, then the sums are taken in list order.
//
// Every value is the same IEEE operation as in the pair-by-pair loop and the sums are taken
// in the same order, so the results are the same bits. (sqrt vectorises because the build
// does not set errno from math functions: -fno-math-errno, CMakeLists.txt.)
#include "scour/fluid/kernel.hpp"
#include "scour/fluid/particles.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace scour::fluid::batch {

inline constexpr int kSize = 64;

// The pairs of row[b0, b1) (b1 - b0 <= kSize) closer than sqrt(re2) to xi whose neighbour j
// passes keep(j), in list order: their indices into js, their squared distances into r2s.
// Returns how many.
template <int D, class Keep>
inline int gather(std::span<const int> row, std::size_t b0, std::size_t b1, std::span<const Vec<D>> x,
                  const Vec<D>& xi, double re2, Keep keep, int* js, double* r2s) {
  int m = 0;
  for (std::size_t t = b0; t < b1; ++t) {
    const int j = row[t];
    const double r2 = (x[j] - xi).squaredNorm();
    js[m] = j;
    r2s[m] = r2;
    m += keep(j) & (r2 < re2);
  }
  return m;
}

// r_t = max(sqrt(r2_t), r_min) and w_t = weight(r_t, re) (eq. 4), for t < m.
inline void weights(const double* r2, int m, double re, double r_min, double* r, double* w) {
  for (int t = 0; t < m; ++t) {
    const double rt = std::max(std::sqrt(r2[t]), r_min);
    const double wt = re / rt - 1.0;
    r[t] = rt;
    w[t] = rt < re ? wt : 0.0;
  }
}

// The same with the higher-order Laplacian's kernel, w_t = hl_weight(r_t, re).
inline void hl_weights(const double* r2, int m, double re, double r_min, double* r, double* w) {
  for (int t = 0; t < m; ++t) {
    const double rt = std::max(std::sqrt(r2[t]), r_min);
    const double wt = re / (rt * rt * rt);
    r[t] = rt;
    w[t] = rt < re ? wt : 0.0;
  }
}

// For each batch of the row's pairs in reach (r^2 < re^2) whose neighbour passes keep(j), in
// list order: fn(js, rs, ws, m) with their indices, clamped distances r and weights w (eq. 4,
// or hl_weight with `hl`).
template <int D, class Keep, class Fn>
inline void in_reach(std::span<const int> row, std::span<const Vec<D>> x, const Vec<D>& xi, double re, double r_min,
                     bool hl, Keep keep, Fn fn) {
  const double re2 = re * re;
  for (std::size_t b0 = 0; b0 < row.size(); b0 += kSize) {
    const std::size_t b1 = std::min(row.size(), b0 + kSize);
    int js[kSize];
    double r2s[kSize], rs[kSize], ws[kSize];
    const int m = gather<D>(row, b0, b1, x, xi, re2, keep, js, r2s);
    if (hl) hl_weights(r2s, m, re, r_min, rs, ws);
    else weights(r2s, m, re, r_min, rs, ws);
    fn(static_cast<const int*>(js), static_cast<const double*>(rs), static_cast<const double*>(ws), m);
  }
}

}  // namespace scour::fluid::batch
