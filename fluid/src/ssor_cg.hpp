#pragma once
// Conjugate gradient preconditioned by block symmetric successive over-relaxation (SSOR), in
// Eisenstat's form: an iteration costs about one product with the matrix, as CG-Jacobi's
// does, but needs fewer iterations.
//
// Why: CG-Jacobi's iterations were 59 % of a 5 mm dam-break step (120 a step); multigrid's
// V-cycle costs four products per iteration and did not pay below a few thousand unknowns.
//
// Splitting. Rows are cut into kBlocks contiguous blocks of about equal entry counts (one
// at fewer than kParallelRows rows), in two phases: blocks 0, 2 are phase 0 and 1, 3 phase 1.
// The sweeps take the rows in the order phase 0 (its blocks side by side, one thread each),
// then phase 1, and L~ is the strictly lower part of A in that order: a row's entries in its
// own block left of it and in the blocks of the earlier phase. E holds the entries between
// blocks of the same phase (none where the blocks are thicker than the reach r_e, as on most
// dam-break steps; Jacobi between those rows otherwise), D the diagonal, W = D / omega and
// L1 = W + L~. Then A = L1 + L1^T + K + E with K = D - 2W, and the preconditioner is
// M = L1 W^-1 L1^T: SSOR of the reordered matrix where E is empty (symmetric positive
// definite for 0 < omega < 2). Two blocks side by side with Jacobi between them, as before
// (0e96d75 and earlier), took 54.3 iterations a step on the 5 mm dam break; this order 44.6.
//
// Eisenstat (1981): CG on A^ = L1^-1 A L1^-T with the diagonal preconditioner W gives the
// iterates of CG on A with M, and A^ v = t + L1^-1 (v + K t + E t) with t = L1^-T v: one
// backward and one forward triangular sweep, each over half of every row. x is updated from
// t directly (x = L1^-T x^), and the true residual r = L1 r^ is summed in the forward sweep
// on the same entries (once near convergence), so convergence is |b - Ax| <= tol |b| as for
// the other solvers.
//
// The blocks do not depend on the thread count, and their partial sums are added in block
// order: the same bits on one thread as on many. On two threads with no entry inside a phase,
// the phases are not separated by barriers: the rows that read the other thread's block wait
// for its flag (SsorCg::solve), and read the same values. The sweeps read rows packed at set-up
// (ssor_kernels.hpp) and sum each in four lanes of fused multiply-adds; where the CPU has
// AVX2 and FMA the lanes are gathered four entries at a time, with the same bits as the
// baseline build of the same kernels. All buffers only grow.
#include "scour/fluid/pressure_solver.hpp"

#include "ssor_kernels.hpp"

#include <array>
#include <atomic>
#include <memory>
#include <vector>

namespace scour::fluid {

class SsorCg final : public PressureSolver {
 public:
  explicit SsorCg(const SolverParams& p);
  SolveStats solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) override;
  std::string_view name() const override { return "cg-ssor"; }

  static constexpr double kOmega = 1.5;
  // The true residual costs a third of an iteration; it is summed only once |r|^2, predicted
  // from r^ . z^ (= r M^-1 r) and their ratio when last summed, is within this factor of the
  // tolerance, and from then on every iteration.
  static constexpr double kCheckMargin = 100.0;
  static constexpr int kBlocks = 4;           // row blocks: two phases of two (the cores we target)
  static constexpr int kParallelRows = 2048;  // fewer rows: one block, one thread

 private:
  // The packed rows (ssor_kernels::Packed) and the vectors of the iteration.
  std::vector<int> col_, seg_, near_col_;
  std::vector<double> val_, near_val_;
  std::vector<double> w_, winv_, k_;  // W, W^-1, K = D - 2W
  std::vector<double> x_, rh_, zh_, ph_, t_, u_;
  std::vector<double> part_a_, part_b_, part_c_;  // per-block partial sums
  std::vector<unsigned char> ok_;                 // per block: rows sorted, diagonal > 0
  std::vector<unsigned char> e_;                  // per block: entries in another block of its phase
  std::vector<int> touch_lo_, touch_hi_;          // per block: its rows at the edge (ssor_kernels::Sums)
  std::array<std::atomic<long>, ssor_kernels::kMaxBlocks> done_{};  // per block: the last sweep done
  std::vector<int> block_start_;                  // first row of each block, and n
  // For a matrix whose rows are not sorted or lack a positive diagonal (never one assembled
  // by assemble_ppe): CG-Jacobi, made on first need.
  std::unique_ptr<PressureSolver> fallback_;
  ssor_kernels::SetupFn setup_ = nullptr;
  ssor_kernels::BackwardFn backward_ = nullptr;
  ssor_kernels::ForwardFn forward_ = nullptr;
  double tol_;
  int max_it_;
};

}  // namespace scour::fluid
