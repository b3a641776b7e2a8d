#include "ssor_cg.hpp"

#include "cg_common.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

#include <omp.h>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#endif

namespace scour::fluid {

// The kernels are written once (ssor_kernels.inc) and compiled twice: for the baseline x86-64
// the build targets, and for AVX2 + FMA, where the lane sums gather four entries at a time.
// Both compute every sum in the same four lanes with fused multiply-adds and add the lanes in
// the same order, so the two give the same bits; the file is built with -ffp-contract=off
// (fluid/CMakeLists.txt), so no other product is fused in one and not the other.
namespace {
namespace ssor_generic {
#define SCOUR_SSOR_LANES_AVX2 0
#include "ssor_kernels.inc"
#undef SCOUR_SSOR_LANES_AVX2
}  // namespace ssor_generic
}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace {
namespace ssor_avx2 {
#define SCOUR_SSOR_LANES_AVX2 1
#include "ssor_kernels.inc"
#undef SCOUR_SSOR_LANES_AVX2
}  // namespace ssor_avx2
}  // namespace
#pragma GCC pop_options
#define SCOUR_SSOR_HAVE_AVX2 1
#endif

namespace {
using cg::total;

bool cpu_has_avx2_fma() {
#ifdef SCOUR_SSOR_HAVE_AVX2
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

}  // namespace

bool ssor_vector_kernels_available() { return cpu_has_avx2_fma(); }

namespace {
// Spins until flag reaches seq (acquire: the rows written before its release are seen).
void wait_for(const std::atomic<long>& flag, long seq) {
  for (unsigned spins = 0; flag.load(std::memory_order_acquire) < seq; ++spins) {
#if defined(__x86_64__) && defined(__GNUC__)
    __builtin_ia32_pause();
#endif
    if ((spins & 1023) == 1023) std::this_thread::yield();
  }
}
}  // namespace

SsorCg::SsorCg(const SolverParams& p)
    : rule_{p.ssor_diagonal != SsorDiagonal::Omega, kSsorOmega, kSsorTau, kSsorFloor},
      tol_(p.tolerance),
      max_it_(p.max_iterations) {
#ifdef SCOUR_SSOR_HAVE_AVX2
  if (p.vector_kernels && cpu_has_avx2_fma()) {
    setup_ = &ssor_avx2::setup_block;
    backward_ = &ssor_avx2::backward_block;
    forward_ = &ssor_avx2::forward_block;
    return;
  }
#endif
  setup_ = &ssor_generic::setup_block;
  backward_ = &ssor_generic::backward_block;
  forward_ = &ssor_generic::forward_block;
}

SolveStats SsorCg::solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  SolveStats s;
  const int n = static_cast<int>(A.rows());
  if (n == 0) return s;
  if (x.size() != n) x.setZero(n);
  const auto un = static_cast<std::size_t>(n);
  // Per row: where its packed segments start and end, and the entries next to the diagonal.
  seg_.resize(4 * un);
  near_col_.resize(2 * un);
  near_val_.resize(2 * un);
  for (auto* v : {&w_, &k_}) v->resize(un);
  // W^-1 and U's sums are read at index n by the modified rule's padding entries.
  for (auto* v : {&winv_, &upper_}) {
    v->resize(un + 1);
    (*v)[un] = 0.0;
  }
  // Vectors the sweeps gather from hold a zero at index n, where padding entries point.
  for (auto* v : {&x_, &rh_, &t_, &u_}) {
    v->resize(un + 1);
    (*v)[un] = 0.0;
  }
  for (auto* v : {&zh_, &ph_}) v->resize(un);
  static_assert(kBlocks % 2 == 0 && kBlocks <= ssor_kernels::kMaxBlocks, "two phases of equal block counts");
  const int nb = n >= kParallelRows ? kBlocks : 1;
  const int phases = nb > 1 ? 2 : 1, per_phase = nb / phases;
  for (auto* v : {&part_a_, &part_b_, &part_c_}) v->resize(static_cast<std::size_t>(nb));
  ok_.resize(static_cast<std::size_t>(nb));
  e_.resize(static_cast<std::size_t>(nb));
  touch_lo_.resize(static_cast<std::size_t>(nb));
  touch_hi_.resize(static_cast<std::size_t>(nb));
  for (auto& d : done_) d.store(0, std::memory_order_relaxed);
  // Block k's packed entries start at outer[lo] + 9 lo: a row keeps at most its off-diagonal
  // entries and pads each of its three segments by at most three.
  const std::size_t cap = static_cast<std::size_t>(A.nonZeros()) + 9 * un;
  if (col_.size() < cap) {
    col_.resize(cap);
    val_.resize(cap);
  }
  // Blocks of about equal entry counts (rows at the free surface have fewer entries, and the
  // sweeps' cost goes with the entries): block k starts at the first row whose entries begin
  // at or past k/nb of them. The cut depends on the matrix only, never on the thread count.
  block_start_.resize(static_cast<std::size_t>(nb) + 1);
  block_start_[0] = 0;
  block_start_[static_cast<std::size_t>(nb)] = n;
  for (int blk = 1; blk < nb; ++blk) {
    const long target = static_cast<long>(A.nonZeros()) * blk / nb;
    const int* o = A.outerIndexPtr();
    block_start_[static_cast<std::size_t>(blk)] = static_cast<int>(std::lower_bound(o, o + n, target) - o);
  }
  const int* starts = block_start_.data();
  const ssor_kernels::Blocks blocks{starts, nb};
  // The blocks of a phase are q = phase, phase + 2, ...: the j-th of them is phases j + phase.
  auto block_of = [phases](int phase, int j) { return phases * j + phase; };

  ssor_kernels::Matrix m{A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr(), n};
  ssor_kernels::Packed pk{col_.data(), val_.data(), seg_.data(), near_col_.data(), near_val_.data(),
                          w_.data(), winv_.data(), k_.data(), upper_.data()};
  // The iterate is kept in x_ (n + 1 long, [n] = 0, so the packed rows can gather from it).
  std::copy(x.data(), x.data() + n, x_.data());
  ssor_kernels::Vectors vec{b.data(), x_.data(), rh_.data(), zh_.data(), ph_.data(), t_.data(), u_.data()};

  double bb = 0, rr = 0, tol2 = 0;
  int it = 0;
  bool ok = true;
  // One OpenMP team for the whole solve; every thread sums the block partials itself, in
  // block order, so all hold the same alpha, beta and residual and take the same exit. Each
  // phase's loop is over its blocks with a static schedule, so a thread gets the same block
  // of a phase in every loop (OpenMP's rule for static loops of one trip count), which the
  // one `nowait` below relies on.
#pragma omp parallel if (nb > 1)
  {
    // Set-up: the packed rows, the residual of the warm start r = b - Ax, r^ = L1^-1 r, z^ = W r^
    // (phase by phase: r^ of a phase-1 row reads the phase-0 rows).
    for (int phase = 0; phase < phases; ++phase) {
#pragma omp for schedule(static)
      for (int j = 0; j < per_phase; ++j) {
        const int blk = block_of(phase, j);
        const ssor_kernels::Sums sums = setup_(m, pk, vec, blocks, blk, m.outer[starts[blk]] + 9 * starts[blk], rule_);
        part_a_[static_cast<std::size_t>(blk)] = sums.a;
        part_b_[static_cast<std::size_t>(blk)] = sums.b;
        part_c_[static_cast<std::size_t>(blk)] = sums.c;
        ok_[static_cast<std::size_t>(blk)] = sums.ok;
        e_[static_cast<std::size_t>(blk)] = sums.e;
        touch_lo_[static_cast<std::size_t>(blk)] = sums.touch_lo;
        touch_hi_[static_cast<std::size_t>(blk)] = sums.touch_hi;
      }  // implicit barrier
    }
    bool my_ok = true, any_e = false;
    for (int blk = 0; blk < nb; ++blk) {
      my_ok = my_ok && ok_[static_cast<std::size_t>(blk)];
      any_e = any_e || e_[static_cast<std::size_t>(blk)];
    }
    const double my_bb = total(part_a_);
    const double my_tol2 = tol_ * tol_ * my_bb;
    double my_rr = total(part_b_), my_rho = total(part_c_), beta = 0;
    double ratio = my_rho > 0 ? my_rr / my_rho : 0.0;  // |r|^2 / (r^ . z^) when |r| was last summed
    int my_it = 0;
    // Two threads on four blocks without entries inside a phase: thread j sweeps blocks 2j
    // (phase 0) and 2j + 1 (phase 1), and where a row reads the other thread's block of the
    // other phase it waits for that block's flag instead of a barrier. The rows that read it
    // are at the block's edge next to it, which the sweep reaches last: the threads seldom wait.
    // Each row reads what it reads in the phase loops: the same bits.
    const bool pipelined = nb == ssor_kernels::kMaxBlocks && omp_get_num_threads() == 2 && !any_e;
    const int j_me = pipelined ? omp_get_thread_num() : 0;
    const int b0 = 2 * j_me, b1 = b0 + 1;  // (pipelined) this thread's phase-0 and phase-1 blocks
    // Backward: block b0 reads block 3 - b0 from its row touch_hi_[b0] down; forward: block b1
    // reads block 3 - b1 from its row touch_lo_[b1] up.
    const int wait_b = pipelined ? std::clamp(touch_hi_[static_cast<std::size_t>(b0)] + 1, starts[b0], starts[b0 + 1]) : 0;
    const int wait_f = pipelined ? std::clamp(touch_lo_[static_cast<std::size_t>(b1)], starts[b1], starts[b1 + 1]) : 0;
    if (my_ok && my_bb != 0 && my_rr > my_tol2) {
      for (;;) {
        // Backward sweep, t = L1^-T p^, the last phase first, with the direction update
        // p^ = z^ + beta p^ on the way (each row reads only its own p^). Forward sweep,
        // u = L1^-1 (p^ + K t + E t), phase 0 first, so that A^ p^ = t + u; and, once the
        // residual is predicted within kCheckMargin of the tolerance, on the same lower
        // entries the true residual r = L1 r^ of the current iterate.
        const bool check = ratio * my_rho <= kCheckMargin * my_tol2;
        if (pipelined) {
          const long seq_b = 2L * my_it + 1, seq_f = seq_b + 1;
          backward_(pk, vec, starts[b1], starts[b1 + 1], my_it == 0, beta);
          done_[static_cast<std::size_t>(b1)].store(seq_b, std::memory_order_release);
          backward_(pk, vec, wait_b, starts[b0 + 1], my_it == 0, beta);
          wait_for(done_[static_cast<std::size_t>(3 - b0)], seq_b);
          backward_(pk, vec, starts[b0], wait_b, my_it == 0, beta);
          const ssor_kernels::Sums s0 = forward_(pk, vec, starts[b0], starts[b0 + 1], check, ssor_kernels::Sums{});
          done_[static_cast<std::size_t>(b0)].store(seq_f, std::memory_order_release);
          ssor_kernels::Sums s1 = forward_(pk, vec, starts[b1], wait_f, check, ssor_kernels::Sums{});
          wait_for(done_[static_cast<std::size_t>(3 - b1)], seq_f);
          s1 = forward_(pk, vec, wait_f, starts[b1 + 1], check, s1);
          part_a_[static_cast<std::size_t>(b0)] = s0.a;
          part_b_[static_cast<std::size_t>(b0)] = s0.b;
          part_a_[static_cast<std::size_t>(b1)] = s1.a;
          part_b_[static_cast<std::size_t>(b1)] = s1.b;
#pragma omp barrier
        } else {
          for (int phase = phases - 1; phase > 0; --phase) {
#pragma omp for schedule(static)
            for (int j = 0; j < per_phase; ++j) {
              const int blk = block_of(phase, j);
              backward_(pk, vec, starts[blk], starts[blk + 1], my_it == 0, beta);
            }  // implicit barrier: the next phase reads this one's t
          }
          // Phase 0 last. Without entries between blocks of one phase, the forward sweep of a
          // phase-0 block reads only its own rows' t: no barrier (the same thread has the block).
#pragma omp for schedule(static) nowait
          for (int j = 0; j < per_phase; ++j) backward_(pk, vec, starts[block_of(0, j)], starts[block_of(0, j) + 1], my_it == 0, beta);
          if (any_e) {
#pragma omp barrier
          }
          for (int phase = 0; phase < phases; ++phase) {
#pragma omp for schedule(static)
            for (int j = 0; j < per_phase; ++j) {
              const int blk = block_of(phase, j);
              const ssor_kernels::Sums sums = forward_(pk, vec, starts[blk], starts[blk + 1], check, ssor_kernels::Sums{});
              part_a_[static_cast<std::size_t>(blk)] = sums.a;
              part_b_[static_cast<std::size_t>(blk)] = sums.b;
            }  // implicit barrier: the next phase reads this one's u
          }
        }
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
        // x = L1^-T x^ moves by alpha t; r^ by alpha A^ p^ = alpha (t + u). Pipelined, each
        // thread updates its own two blocks, 2j and 2j + 1, in one loop.
        if (pipelined) {
          ssor_kernels::update2(pk, vec, starts[b0], starts[b0 + 1], starts[b1], starts[b1 + 1], alpha,
                                part_c_[static_cast<std::size_t>(b0)], part_c_[static_cast<std::size_t>(b1)]);
#pragma omp barrier
        } else {
#pragma omp for schedule(static)
          for (int blk = 0; blk < nb; ++blk) {
            part_c_[static_cast<std::size_t>(blk)] = ssor_kernels::update(pk, vec, starts[blk], starts[blk + 1], alpha);
          }  // implicit barrier
        }  // the next sweeps read the other thread's rows only behind a flag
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
  std::copy(x_.data(), x_.data() + n, x.data());
  if (!ok) {
    if (!fallback_) fallback_ = make_pressure_solver({SolverType::CgJacobi, tol_, max_it_});
    return fallback_->solve(A, b, x);
  }
  return cg::finish(bb, rr, tol2, it, x);
}

}  // namespace scour::fluid
