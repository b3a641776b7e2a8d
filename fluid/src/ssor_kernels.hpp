#pragma once
// The data the block-SSOR kernels work on (ssor_cg.cpp, ssor_kernels.inc), in plain pointers
// so that the kernels can be compiled once per instruction set.
//
// Packed rows. The sweeps read each row in three segments, copied out of the CSR matrix at
// set-up: U, the entries right of the diagonal inside the row's block and those in the blocks
// of the later phase; L, those left of it inside the block and those in the blocks of the
// earlier phase; E, those in the other blocks of its own phase. The entry of U and of L next
// to the diagonal (the value the row just before wrote) is kept apart and applied last, in
// one fused multiply-add, so the row's other products need not wait for it. Each segment is
// padded to a multiple of four with zero entries whose column is n, where every gathered
// vector holds a zero.
#include <algorithm>

namespace scour::fluid::ssor_kernels {

struct Matrix {
  const int* outer;
  const int* inner;
  const double* val;
  int n;
};

struct Packed {
  int* col;
  double* val;
  int* seg;        // per row i: seg[4i..4i+3] = starts of U, L, E and the end of E
  int* near_col;   // per row i: [2i] the U entry next to the diagonal, [2i+1] the L one (n: none)
  double* near_val;
  double* w;       // W
  double* winv;    // W^-1 (n + 1 long: [n] = 0)
  double* k;       // K = D - 2W
  double* upper;   // per row: the sum of its U entries (n + 1 long: [n] = 0), for the modified W
};

// How the set-up makes W. modified: w_i = max(d_i - sum over row i's L entries a_ij of
// (a_ij / w_j) ((1 - tau) a_ij + tau u_j), floor d_i), with u_j the sum of row j's U entries
// (ssor_cg.hpp has why); otherwise w_i = d_i / omega.
struct DiagonalRule {
  bool modified;
  double omega;
  double tau;
  double floor;
};

struct Vectors {
  const double* b;
  double* x;   // the iterate (n + 1 long, [n] = 0)
  double* rh;  // r^ = L1^-1 r (n + 1 long, [n] = 0)
  double* zh;  // z^ = W r^
  double* ph;  // p^
  double* t;   // t = L1^-T p^ (n + 1 long, [n] = 0)
  double* u;   // u = L1^-1 (p^ + K t + E t) (n + 1 long, [n] = 0)
};

struct Sums {
  double a = 0, b = 0, c = 0;
  bool ok = true;
  bool e = false;  // set-up: some row has entries in another block of its phase
  // Set-up of four blocks: the lowest and the highest row of block blk with entries in block
  // 3 - blk (the block of the other phase that the other of two threads sweeps); hi < lo if none.
  int touch_lo = 1 << 30, touch_hi = -1;
};

// Row blocks: block q is rows [start[q], start[q + 1]), count of them. With more than one,
// even blocks are phase 0 and odd ones phase 1: the forward sweep does phase 0, then phase 1
// (the backward sweep the reverse), and the blocks of one phase at the same time.
inline constexpr int kMaxBlocks = 4;
struct Blocks {
  const int* start;
  int count;
};

// Packs the rows of block blk from entry `base` on, and for them computes W by `rule`,
// r = b - Ax, r^ and z^ (W and r^ read the blocks of earlier phases: they must be set up first). Sums: a = |b|^2,
// b = |r|^2, c = r^ . z^; ok = rows sorted by column with a positive diagonal; e as above.
using SetupFn = Sums (*)(const Matrix& m, const Packed& p, const Vectors& v, const Blocks& bl, int blk, int base,
                         const DiagonalRule& rule);
// t = L1^-T p^ on rows [lo, hi), p^ = z^ (first) or z^ + beta p^ updated on the way.
using BackwardFn = void (*)(const Packed& p, const Vectors& v, int lo, int hi, bool first, double beta);
// u = L1^-1 (p^ + K t + E t) on rows [lo, hi). Sums, added on to `from` row by row: a = p^ . (t + u);
// with `check`, b = |r|^2 of the true residual r = L1 r^.
using ForwardFn = Sums (*)(const Packed& p, const Vectors& v, int lo, int hi, bool check, Sums from);

// x += alpha t, r^ -= alpha (t + u), z^ = W r^ on row i; returns its r^ . z^.
inline double update_row(const Packed& p, const Vectors& v, int i, double alpha) {
  v.x[i] += alpha * v.t[i];
  v.rh[i] -= alpha * (v.t[i] + v.u[i]);
  v.zh[i] = p.w[i] * v.rh[i];
  return v.rh[i] * v.zh[i];
}

// The update on rows [lo, hi); returns their r^ . z^, summed in row order.
inline double update(const Packed& p, const Vectors& v, int lo, int hi, double alpha) {
  double rz = 0;
  for (int i = lo; i < hi; ++i) rz += update_row(p, v, i, alpha);
  return rz;
}

// The update on two blocks, [lo0, hi0) and [lo1, hi1), their rows taken in turn: each block's
// r^ . z^ is still summed in its row order (the same bits as two calls of update), but the two
// chains of dependent additions, which bound the loop, now overlap.
inline void update2(const Packed& p, const Vectors& v, int lo0, int hi0, int lo1, int hi1, double alpha,
                    double& rz0, double& rz1) {
  double s0 = 0, s1 = 0;
  const int common = std::min(hi0 - lo0, hi1 - lo1);
  for (int k = 0; k < common; ++k) {
    s0 += update_row(p, v, lo0 + k, alpha);
    s1 += update_row(p, v, lo1 + k, alpha);
  }
  for (int i = lo0 + common; i < hi0; ++i) s0 += update_row(p, v, i, alpha);
  for (int i = lo1 + common; i < hi1; ++i) s1 += update_row(p, v, i, alpha);
  rz0 = s0;
  rz1 = s1;
}

}  // namespace scour::fluid::ssor_kernels
