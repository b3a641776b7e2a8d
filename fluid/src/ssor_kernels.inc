// Block-SSOR kernels (ssor_kernels.hpp), included by ssor_cg.cpp once per instruction set
// inside its own namespace, with SCOUR_SSOR_LANES_AVX2 set to 1 for the AVX2 + FMA build.
// No templates or library inline functions in here: each copy must hold only its own code.

// Sum of val[k] x[col[k]] over a padded segment [from, to): entry k goes to lane k mod 4, each
// lane a chain of fused multiply-adds from +0, and the lanes are added as (l0 + l2) + (l1 + l3).
// The AVX2 build gathers the four entries of a group into one register; the bits are the same.
inline double lanes(const int* col, const double* val, int from, int to, const double* x) {
#if SCOUR_SSOR_LANES_AVX2
  // (The masked gather, all lanes on: GCC 12's plain one warns of an uninitialised source.)
  const __m256d zero = _mm256_setzero_pd(), all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  __m256d acc = zero;
  for (int k = from; k < to; k += 4) {
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(col + k));
    acc = _mm256_fmadd_pd(_mm256_loadu_pd(val + k), _mm256_mask_i32gather_pd(zero, x, c, all, 8), acc);
  }
  const __m128d h = _mm_add_pd(_mm256_castpd256_pd128(acc), _mm256_extractf128_pd(acc, 1));
  return _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
#else
  double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
  for (int k = from; k < to; k += 4) {
    a0 = __builtin_fma(val[k], x[col[k]], a0);
    a1 = __builtin_fma(val[k + 1], x[col[k + 1]], a1);
    a2 = __builtin_fma(val[k + 2], x[col[k + 2]], a2);
    a3 = __builtin_fma(val[k + 3], x[col[k + 3]], a3);
  }
  return (a0 + a2) + (a1 + a3);
#endif
}

// The same sum over one segment for two vectors at once (the entries are read once).
inline void lanes2(const int* col, const double* val, int from, int to, const double* x, const double* y, double& sx,
                   double& sy) {
#if SCOUR_SSOR_LANES_AVX2
  const __m256d zero = _mm256_setzero_pd(), all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  __m256d ax = zero, ay = zero;
  for (int k = from; k < to; k += 4) {
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(col + k));
    const __m256d v = _mm256_loadu_pd(val + k);
    ax = _mm256_fmadd_pd(v, _mm256_mask_i32gather_pd(zero, x, c, all, 8), ax);
    ay = _mm256_fmadd_pd(v, _mm256_mask_i32gather_pd(zero, y, c, all, 8), ay);
  }
  const __m128d hx = _mm_add_pd(_mm256_castpd256_pd128(ax), _mm256_extractf128_pd(ax, 1));
  const __m128d hy = _mm_add_pd(_mm256_castpd256_pd128(ay), _mm256_extractf128_pd(ay, 1));
  sx = _mm_cvtsd_f64(_mm_add_sd(hx, _mm_unpackhi_pd(hx, hx)));
  sy = _mm_cvtsd_f64(_mm_add_sd(hy, _mm_unpackhi_pd(hy, hy)));
#else
  sx = lanes(col, val, from, to, x);
  sy = lanes(col, val, from, to, y);
#endif
}

// Copies entries [from, to) of a CSR row to the packed arrays at pos; returns the position
// past them.
inline int put(const ssor_kernels::Matrix& m, const ssor_kernels::Packed& p, int from, int to, int pos) {
  for (int k = from; k < to; ++k, ++pos) {
    p.col[pos] = m.inner[k];
    p.val[pos] = m.val[k];
  }
  return pos;
}

// Pads the segment that started at `start` to a multiple of four with zero entries at column n.
inline int pad(const ssor_kernels::Packed& p, int start, int pos, int n) {
  for (; ((pos - start) & 3) != 0; ++pos) {
    p.col[pos] = n;
    p.val[pos] = 0.0;
  }
  return pos;
}

// Block q's phase (ssor_kernels::Blocks), restated here so that no inline function is shared
// between the two builds.
inline int phase(int q, int nb) { return nb > 1 ? q % 2 : 0; }

inline ssor_kernels::Sums setup_block(const ssor_kernels::Matrix& m, const ssor_kernels::Packed& p,
                                      const ssor_kernels::Vectors& v, const ssor_kernels::Blocks& bl, int blk,
                                      int base, const ssor_kernels::DiagonalRule& rule) {
  ssor_kernels::Sums s;
  const int n = m.n, nb = bl.count;
  const int lo = bl.start[blk], hi = bl.start[blk + 1];
  const int my_phase = phase(blk, nb);
  // Block starts, those past the last block beyond every column.
  int lim[ssor_kernels::kMaxBlocks];
  for (int q = 0; q < ssor_kernels::kMaxBlocks; ++q) lim[q] = q < nb ? bl.start[q] : n + 1;
  int pos = base;
  for (int i = lo; i < hi; ++i) {
    const int begin = m.outer[i], end = m.outer[i + 1];
    // Without branches: for every block start, the entries left of it (positions, once the row
    // is known to be sorted: block q's entries are [at[q], at[q + 1])), and those left of the
    // diagonal; then sortedness.
    static_assert(ssor_kernels::kMaxBlocks == 4, "the count below is written for four blocks");
    int below_1 = 0, below_2 = 0, below_3 = 0, below_i = 0, unsorted = 0;
    for (int k = begin; k < end; ++k) {
      const int c = m.inner[k];
      below_1 += c < lim[1];
      below_2 += c < lim[2];
      below_3 += c < lim[3];
      below_i += c < i;
    }
    for (int k = begin + 1; k < end; ++k) unsorted += m.inner[k] <= m.inner[k - 1];
    const int at[ssor_kernels::kMaxBlocks + 1] = {begin, begin + below_1, begin + below_2, begin + below_3, end};
    const int a = at[blk], d = begin + below_i, h = at[blk + 1];
    const bool has_diag = d < end && m.inner[d] == i;
    const int u0 = has_diag ? d + 1 : d;  // first entry right of the diagonal
    const double dii = has_diag ? m.val[d] : 0.0;
    s.ok = s.ok && unsorted == 0 && dii > 0;
    int* seg = p.seg + 4 * i;
    // U: its first entry (the column next above i) apart, the rest of the row's block right of
    // the diagonal, then the blocks of later phases.
    const bool has_u = u0 < h;
    p.near_col[2 * i] = has_u ? m.inner[u0] : n;
    p.near_val[2 * i] = has_u ? m.val[u0] : 0.0;
    seg[0] = pos;
    pos = put(m, p, has_u ? u0 + 1 : h, h, pos);
    for (int q = 0; q < nb; ++q)
      if (phase(q, nb) > my_phase) pos = put(m, p, at[q], at[q + 1], pos);
    pos = pad(p, seg[0], pos, n);
    // L: the blocks of earlier phases, then the row's block left of the diagonal, its last
    // entry (the column next below i) apart.
    const bool has_l = a < d;
    p.near_col[2 * i + 1] = has_l ? m.inner[d - 1] : n;
    p.near_val[2 * i + 1] = has_l ? m.val[d - 1] : 0.0;
    seg[1] = pos;
    for (int q = 0; q < nb; ++q)
      if (phase(q, nb) < my_phase) pos = put(m, p, at[q], at[q + 1], pos);
    pos = pad(p, seg[1], put(m, p, a, has_l ? d - 1 : a, pos), n);
    // E: the other blocks of the same phase (swept at the same time; Jacobi between them).
    seg[2] = pos;
    for (int q = 0; q < nb; ++q)
      if (q != blk && phase(q, nb) == my_phase) pos = put(m, p, at[q], at[q + 1], pos);
    pos = pad(p, seg[2], pos, n);
    s.e = s.e || pos > seg[2];
    if (nb == ssor_kernels::kMaxBlocks) {
      const int q = nb - 1 - blk;
      const bool touches = at[q + 1] > at[q];
      s.touch_lo = touches && i < s.touch_lo ? i : s.touch_lo;
      s.touch_hi = touches ? i : s.touch_hi;
    }
    seg[3] = pos;
    // W. The modified rule reads, for each L entry a_ij, row j's W^-1 and U sum, set before
    // (row j is earlier in the sweep); padding entries read index n, where both are 0.
    double wi = dii / rule.omega, winv = dii > 0 ? rule.omega / dii : 0.0;
    if (rule.modified) {
      double upper = p.near_val[2 * i];
      for (int k = seg[0]; k < seg[1]; ++k) upper += p.val[k];
      p.upper[i] = upper;
      const double keep = 1.0 - rule.tau;
      double drop = 0;
      for (int k = seg[1]; k < seg[2]; ++k) {
        const int j = p.col[k];
        const double a = p.val[k];
        drop += a * p.winv[j] * (keep * a + rule.tau * p.upper[j]);
      }
      const int j = p.near_col[2 * i + 1];
      const double a = p.near_val[2 * i + 1];
      drop += a * p.winv[j] * (keep * a + rule.tau * p.upper[j]);
      const double least = rule.floor * dii;
      wi = dii - drop >= least ? dii - drop : least;  // (also where dii - drop is NaN)
      winv = dii > 0 ? 1.0 / wi : 0.0;
    }
    p.w[i] = wi;
    p.winv[i] = winv;
    p.k[i] = dii - 2.0 * wi;
    // r = b - Ax of the warm start on the packed row (x is n + 1 long here, [n] = 0), and
    // r^ = L1^-1 r by forward substitution.
    double ax = lanes(p.col, p.val, seg[0], seg[1], v.x) + lanes(p.col, p.val, seg[1], seg[2], v.x);
    if (seg[3] > seg[2]) ax += lanes(p.col, p.val, seg[2], seg[3], v.x);
    ax += (dii * v.x[i] + p.near_val[2 * i] * v.x[p.near_col[2 * i]]) + p.near_val[2 * i + 1] * v.x[p.near_col[2 * i + 1]];
    const double ri = v.b[i] - ax;
    const double older = lanes(p.col, p.val, seg[1], seg[2], v.rh);
    v.rh[i] = __builtin_fma(-p.near_val[2 * i + 1] * p.winv[i], v.rh[p.near_col[2 * i + 1]], (ri - older) * p.winv[i]);
    v.zh[i] = p.w[i] * v.rh[i];
    s.a += v.b[i] * v.b[i];
    s.b += ri * ri;
    s.c += v.rh[i] * v.zh[i];
  }
  return s;
}

inline void backward_block(const ssor_kernels::Packed& p, const ssor_kernels::Vectors& v, int lo, int hi, bool first,
                           double beta) {
  for (int i = hi - 1; i >= lo; --i) {
    const double pi = first ? v.zh[i] : v.zh[i] + beta * v.ph[i];
    v.ph[i] = pi;
    const int* seg = p.seg + 4 * i;
    const double older = lanes(p.col, p.val, seg[0], seg[1], v.t);
    v.t[i] = __builtin_fma(-p.near_val[2 * i] * p.winv[i], v.t[p.near_col[2 * i]], (pi - older) * p.winv[i]);
  }
}

inline ssor_kernels::Sums forward_block(const ssor_kernels::Packed& p, const ssor_kernels::Vectors& v, int lo, int hi,
                                        bool check, ssor_kernels::Sums s) {
  for (int i = lo; i < hi; ++i) {
    const int* seg = p.seg + 4 * i;
    const double et = seg[3] > seg[2] ? lanes(p.col, p.val, seg[2], seg[3], v.t) : 0.0;
    const double c = v.ph[i] + p.k[i] * v.t[i] + et;
    const int nc = p.near_col[2 * i + 1];
    const double nv = p.near_val[2 * i + 1];
    double older, older_r = 0;
    if (check)
      lanes2(p.col, p.val, seg[1], seg[2], v.u, v.rh, older, older_r);
    else
      older = lanes(p.col, p.val, seg[1], seg[2], v.u);
    const double ui = __builtin_fma(-nv * p.winv[i], v.u[nc], (c - older) * p.winv[i]);
    v.u[i] = ui;
    s.a += v.ph[i] * (v.t[i] + ui);
    if (check) {
      const double ri = __builtin_fma(nv, v.rh[nc], p.w[i] * v.rh[i] + older_r);
      s.b += ri * ri;
    }
  }
  return s;
}
