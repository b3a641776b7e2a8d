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
// dam-break steps; Jacobi between those rows otherwise), D the diagonal, W a positive
// diagonal (below) and L1 = W + L~. Then A = L1 + L1^T + K + E with K = D - 2W, and the
// preconditioner is M = L1 W^-1 L1^T, symmetric positive definite for any W > 0. Two blocks
// side by side with Jacobi between them, as before (0e96d75 and earlier), took 54.3 iterations
// a step on the 5 mm dam break; this order 44.6 (with W = D / 1.5).
//
// The diagonal W. M - A = (W - D) + L~ W^-1 L~^T - E. Classic SSOR takes W = D / omega
// (the classic choice, omega = 1.5, is kept as SsorDiagonal::Omega). The default, the relaxed
// modified rule (Gustafsson's modified incomplete factorisation, with only the diagonal free
// as in Pommerell's D-ILU), picks w_i so that row i of M - A sums to zero in the fraction tau,
// and only its diagonal entry vanishes in the rest:
//   w_i = d_i - sum_{j in L~(i)} (a_ij / w_j) ((1 - tau) a_ij + tau u_j),  u_j = sum_{k in U(j)} a_jk,
// with U(j) the entries of row j right of its diagonal in the sweep order (L~'s transpose),
// and w_i at least kSsorFloor d_i. Keeping the row sums makes M nearly exact on smooth vectors,
// the error that SSOR's iterations spend longest on: on the dam break it takes 20-30 % fewer
// iterations than omega = 1.5 (30.4 against 38.3 a step at 5 mm, 52.9 against 73.5 at
// 2.5 mm), more the finer the spacing. tau < 1 and the floor keep the pivots away from zero:
// in the interior, where u_j is about half of d_j, the recursion with tau = 1 settles at w = d/2
// as a double root, and tau = 1 took 56 iterations a step at 5 mm. kSsorTau and kSsorFloor were chosen
// on the dam break at 5, 2.5 and 1.6 mm, the erodible dam break and the seawall's first 0.5 s
// (docs/performance.md). Where E is not empty its entries are left out of u_j. In 3D these
// constants took 7-8 % more iterations than classic SSOR, so FluidSolver<3> keeps classic
// (resolved_ssor_diagonal); a solver made directly takes the modified rule.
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
  std::vector<double> w_, winv_, k_, upper_;  // W, W^-1, K = D - 2W, U's row sums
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
  ssor_kernels::DiagonalRule rule_;
  double tol_;
  int max_it_;
};

}  // namespace scour::fluid
