#include "ssor_cg.hpp"

#include "cg_common.hpp"

#include <cmath>

namespace scour::fluid {

namespace {
using cg::products;
using cg::total;

// One row of a triangular sweep, (c - sum_k a_k v_k) / w over the entries [from, to), where
// entry `newest` (the first or the last, the one next to the diagonal) holds the value the
// row just before wrote. Its product is taken last, in one fused multiply-add, so the row's
// other products need not wait for it. (With this and four partial sums instead of two, an
// iteration on 3 540 unknowns went from 133 to 114 us on one thread.)
inline double sweep_row(const int* inner, const double* val, int from, int to, int newest, const double* v,
                        double c, double winv) {
  if (from == to) return c * winv;
  const double older = newest == from ? products(inner, val, from + 1, to, v) : products(inner, val, from, to - 1, v);
  return std::fma(-val[newest] * winv, v[inner[newest]], (c - older) * winv);
}

}  // namespace

SolveStats SsorCg::solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  SolveStats s;
  const int n = static_cast<int>(A.rows());
  if (n == 0) return s;
  if (x.size() != n) x.setZero(n);
  const auto un = static_cast<std::size_t>(n);
  for (auto* v : {&in_lo_, &diag_at_, &in_hi_}) v->resize(un);
  for (auto* v : {&w_, &winv_, &k_, &rh_, &zh_, &ph_, &t_, &u_}) v->resize(un);
  const int nb = n >= kParallelRows ? kBlocks : 1;
  for (auto* v : {&part_a_, &part_b_, &part_c_}) v->resize(static_cast<std::size_t>(nb));
  ok_.resize(static_cast<std::size_t>(nb));

  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* val = A.valuePtr();
  const double* bv = b.data();
  double* xv = x.data();
  int* in_lo = in_lo_.data();
  int* diag_at = diag_at_.data();
  int* in_hi = in_hi_.data();
  double *w = w_.data(), *winv = winv_.data(), *kd = k_.data();
  double *rh = rh_.data(), *zh = zh_.data(), *ph = ph_.data(), *t = t_.data(), *u = u_.data();
  auto first_row = [n, nb](int blk) { return static_cast<int>(static_cast<long>(n) * blk / nb); };

  double bb = 0, rr = 0, tol2 = 0;
  int it = 0;
  bool ok = true;
  // One OpenMP team for the whole solve; every thread sums the block partials itself, in
  // block order, so all hold the same alpha, beta and residual and take the same exit.
#pragma omp parallel if (nb > 1)
  {
    // Set-up, the residual of the warm start r = b - Ax, and r^ = L1^-1 r, z^ = W r^.
#pragma omp for schedule(static)
    for (int blk = 0; blk < nb; ++blk) {
      const int lo = first_row(blk), hi = first_row(blk + 1);
      double bb_c = 0, rr_c = 0, rz_c = 0;
      bool ok_c = true;
      for (int i = lo; i < hi; ++i) {
        const int begin = outer[i], end = outer[i + 1];
        for (int k = begin + 1; k < end; ++k) ok_c = ok_c && inner[k] > inner[k - 1];
        int a = begin;
        while (a < end && inner[a] < lo) ++a;
        int d = a;
        while (d < end && inner[d] < i) ++d;
        int h = d;
        while (h < end && inner[h] < hi) ++h;
        const double dii = (d < end && inner[d] == i) ? val[d] : 0.0;
        ok_c = ok_c && dii > 0;
        in_lo[i] = a;
        diag_at[i] = d;
        in_hi[i] = h;
        w[i] = dii / kOmega;
        winv[i] = dii > 0 ? kOmega / dii : 0.0;
        kd[i] = dii - 2.0 * w[i];
        const double ri = bv[i] - products(inner, val, begin, end, xv);
        rh[i] = (ri - products(inner, val, a, d, rh)) * winv[i];
        zh[i] = w[i] * rh[i];
        bb_c += bv[i] * bv[i];
        rr_c += ri * ri;
        rz_c += rh[i] * zh[i];
      }
      part_a_[static_cast<std::size_t>(blk)] = bb_c;
      part_b_[static_cast<std::size_t>(blk)] = rr_c;
      part_c_[static_cast<std::size_t>(blk)] = rz_c;
      ok_[static_cast<std::size_t>(blk)] = ok_c;
    }  // implicit barrier
    bool my_ok = true;
    for (unsigned char o : ok_) my_ok = my_ok && o;
    const double my_bb = total(part_a_);
    const double my_tol2 = tol_ * tol_ * my_bb;
    double my_rr = total(part_b_), my_rho = total(part_c_), beta = 0;
    double ratio = my_rho > 0 ? my_rr / my_rho : 0.0;  // |r|^2 / (r^ . z^) when |r| was last summed
    int my_it = 0;
    if (my_ok && my_bb != 0 && my_rr > my_tol2) {
      for (;;) {
        // Backward sweep, t = L1^-T p^, with the direction update p^ = z^ + beta p^ on the
        // way (each row reads only its own p^).
#pragma omp for schedule(static)
        for (int blk = 0; blk < nb; ++blk) {
          const int lo = first_row(blk), hi = first_row(blk + 1);
          for (int i = hi - 1; i >= lo; --i) {
            const double pi = my_it == 0 ? zh[i] : zh[i] + beta * ph[i];
            ph[i] = pi;
            t[i] = sweep_row(inner, val, diag_at[i] + 1, in_hi[i], diag_at[i] + 1, t, pi, winv[i]);
          }
        }  // implicit barrier: the forward sweep reads other blocks' t
        // Forward sweep, u = L1^-1 (p^ + K t + E t), so that A^ p^ = t + u; and, once the
        // residual is predicted within kCheckMargin of the tolerance, on the same lower
        // entries the true residual r = L1 r^ of the current iterate.
        const bool check = ratio * my_rho <= kCheckMargin * my_tol2;
#pragma omp for schedule(static)
        for (int blk = 0; blk < nb; ++blk) {
          const int lo = first_row(blk), hi = first_row(blk + 1);
          double pq_c = 0, rr_c = 0;
          for (int i = lo; i < hi; ++i) {
            const double et = products(inner, val, outer[i], in_lo[i], t) + products(inner, val, in_hi[i], outer[i + 1], t);
            const double ui =
                sweep_row(inner, val, in_lo[i], diag_at[i], diag_at[i] - 1, u, ph[i] + kd[i] * t[i] + et, winv[i]);
            u[i] = ui;
            pq_c += ph[i] * (t[i] + ui);
            if (check) {
              const double ri = w[i] * rh[i] + products(inner, val, in_lo[i], diag_at[i], rh);
              rr_c += ri * ri;
            }
          }
          part_a_[static_cast<std::size_t>(blk)] = pq_c;
          part_b_[static_cast<std::size_t>(blk)] = rr_c;
        }  // implicit barrier
        if (check) {
          my_rr = total(part_b_);
          ratio = my_rho > 0 ? my_rr / my_rho : 0.0;
          if (!(my_rr > my_tol2)) break;
        }
        if (my_it >= max_it_) {
          if (!check) my_rr = ratio * my_rho;  // (an estimate: the solve failed anyway)
          break;
        }
        const double alpha = my_rho / total(part_a_);
        // x = L1^-T x^ moves by alpha t; r^ by alpha A^ p^ = alpha (t + u).
#pragma omp for schedule(static)
        for (int blk = 0; blk < nb; ++blk) {
          const int lo = first_row(blk), hi = first_row(blk + 1);
          double rz_c = 0;
          for (int i = lo; i < hi; ++i) {
            xv[i] += alpha * t[i];
            rh[i] -= alpha * (t[i] + u[i]);
            zh[i] = w[i] * rh[i];
            rz_c += rh[i] * zh[i];
          }
          part_c_[static_cast<std::size_t>(blk)] = rz_c;
        }  // implicit barrier
        const double rho_new = total(part_c_);
        beta = rho_new / my_rho;
        my_rho = rho_new;
        ++my_it;
      }
    }
#pragma omp single
    {
      ok = my_ok;
      bb = my_bb;
      rr = my_rr;
      tol2 = my_tol2;
      it = my_it;
    }
  }
  if (!ok) {
    if (!fallback_) fallback_ = make_pressure_solver({SolverType::CgJacobi, tol_, max_it_});
    return fallback_->solve(A, b, x);
  }
  return cg::finish(bb, rr, tol2, it, x);
}

}  // namespace scour::fluid
