// cg-ssor (fluid/src/ssor_cg.hpp): block-SSOR CG in Eisenstat's form agrees with CHOLMOD on
// any thread count and with either build of its kernels, takes a textbook SSOR-PCG's
// iterations in its two-phase order, and its diagonal rule by dimension.
#include "scour/fluid/fluid_solver.hpp"
#include "scour/fluid/ppe.hpp"
#include "scour/fluid/pressure_solver.hpp"

#include "../support/ppe_scene.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <random>

using namespace scour::fluid;
using namespace scour::testing;

// Block-SSOR CG in Eisenstat's form: CHOLMOD's solution, a true residual |b - Ax| within the
// tolerance (the solver sums it only near convergence; here it is recomputed from scratch),
// fewer than half of CG-Jacobi's iterations, and the same bits on one thread as on two, on a
// system large enough for two row blocks (SsorCg::kParallelRows).
TEST(fluid_ppe, ssor_cg_agrees_with_cholmod_in_fewer_iterations_at_any_thread_count) {
  const double l0 = 0.01;
  for (const int side : {30, 70}) {  // one block (870 unknowns), two blocks (4 830)
    SCOPED_TRACE(side);
    Scene s = block(side, side, l0, 13);
    PpeSystem sys = assemble(s, l0);
    const double tol = 1e-10;
    auto chol = make_pressure_solver({SolverType::Cholmod, tol, 1});
    Eigen::VectorXd x_chol = Eigen::VectorXd::Zero(sys.A.rows());
    ASSERT_TRUE(chol->solve(sys.A, sys.b, x_chol).converged);
    auto jac = make_pressure_solver({SolverType::CgJacobi, tol, 100000});
    Eigen::VectorXd x_jac = Eigen::VectorXd::Zero(sys.A.rows());
    const SolveStats s_jac = jac->solve(sys.A, sys.b, x_jac);
    const ThreadedSolve ssor = solve_on_one_and_two_threads(SolverType::CgSsor, sys, tol);
    EXPECT_LE((sys.b - sys.A * ssor.x).norm(), 1.05 * tol * sys.b.norm());
    EXPECT_LT((ssor.x - x_chol).norm(), 1e-8 * x_chol.norm());
    EXPECT_LT(ssor.stats.iterations, s_jac.iterations / 2) << ssor.stats.iterations << " against " << s_jac.iterations;
    EXPECT_EQ(make_pressure_solver({SolverType::CgSsor, tol, 10})->name(), "cg-ssor");
  }
}

// Warm-started, as in a run: a sequence of right-hand sides drifting by 1 % a solve. Each
// result meets |b - Ax| <= tol |b| (checked here from scratch), a start at the solution
// takes no iteration, and the warm starts take fewer iterations than the cold one.
TEST(fluid_ppe, ssor_cg_warm_starts_meet_the_tolerance) {
  const double l0 = 0.01;
  Scene s = block(60, 50, l0, 17);
  PpeSystem sys = assemble(s, l0);
  const double tol = 1e-8;
  auto ssor = make_pressure_solver({SolverType::CgSsor, tol, 100000});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
  Eigen::VectorXd b = sys.b;
  const SolveStats cold = ssor->solve(sys.A, b, x);
  ASSERT_TRUE(cold.converged);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.99, 1.01);
  for (int k = 0; k < 5; ++k) {
    for (Eigen::Index i = 0; i < b.size(); ++i) b[i] *= u(rng);
    const SolveStats st = ssor->solve(sys.A, b, x);
    ASSERT_TRUE(st.converged);
    EXPECT_LE((b - sys.A * x).norm(), tol * b.norm()) << "solve " << k;
    EXPECT_LT(st.iterations, cold.iterations) << "solve " << k;
  }
  const SolveStats again = ssor->solve(sys.A, b, x);
  EXPECT_LE(again.iterations, 1);
}

// The SSOR sweeps run on AVX2 + FMA where the CPU has them (SolverParams::vector_kernels)
// and on the baseline build of the same kernels otherwise. Both sum each packed row in the
// same four lanes of fused multiply-adds, so a run gives the same bits on either. Checked on
// one and on two row blocks, cold and warm-started, and on blocks with holes (a fifth of
// the particles out of the system: rows of every length, some with no lower or no upper
// part): the same iterations, the same bits, and the tolerance met.
TEST(fluid_ppe, ssor_cg_vector_kernels_give_the_baseline_bits) {
  if (!ssor_vector_kernels_available()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  const double l0 = 0.01;
  const double tol = 1e-8;
  for (const int side : {30, 70}) {
    for (const bool holes : {false, true}) {
      SCOPED_TRACE(testing::Message() << side << (holes ? " with holes" : ""));
      Scene s = block(side, side, l0, 23);
      if (holes) {
        std::mt19937 rng(29);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (std::size_t i = 0; i < s.x.size(); ++i)
          if (s.unknown[i] && u(rng) < 0.2) s.unknown[i] = 0;
      }
      PpeSystem sys = assemble(s, l0);
      Eigen::VectorXd b_warm = sys.b;
      std::mt19937 rng(31);
      std::uniform_real_distribution<double> u(0.99, 1.01);
      for (Eigen::Index i = 0; i < b_warm.size(); ++i) b_warm[i] *= u(rng);
      std::vector<Eigen::VectorXd> results;
      std::vector<int> iterations;
      for (const bool vector : {true, false}) {
        SolverParams p{SolverType::CgSsor, tol, 100000};
        p.vector_kernels = vector;
        auto solver = make_pressure_solver(p);
        Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
        for (const Eigen::VectorXd* b : {&sys.b, &b_warm}) {
          const SolveStats st = solver->solve(sys.A, *b, x);
          ASSERT_TRUE(st.converged);
          EXPECT_LE((*b - sys.A * x).norm(), tol * b->norm());
          results.push_back(x);
          iterations.push_back(st.iterations);
        }
      }
      for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(iterations[k], iterations[k + 2]) << (k == 0 ? "cold" : "warm");
        ASSERT_EQ(results[k].size(), results[k + 2].size());
        EXPECT_EQ(0, std::memcmp(results[k].data(), results[k + 2].data(), sizeof(double) * results[k].size()))
            << (k == 0 ? "cold" : "warm") << ": the two builds of the kernels differ";
      }
    }
  }
}

namespace {
// The diagonal W of the textbook preconditioner below: classic SSOR's D / omega, or the
// relaxed modified rule of ssor_cg.hpp, written here from its formula in the sweep order.
struct WRule {
  bool modified;
  double omega = kSsorOmega, tau = kSsorTau, floor = kSsorFloor;
};

// Textbook SSOR-preconditioned CG on A (no Eisenstat form): z = M^-1 r with M = L1 W^-1 L1^T,
// W by `rule` from P and L1 = W + the strictly lower part of P (A, or A with entries dropped)
// in the sweep order `order` (order[k] = the row swept k-th), by two triangular solves; stops
// once the recurrence's residual is within tol |b|. Returns the iterations (updates of x).
int textbook_ssor_pcg_iterations(const SparseMatrix& A, const SparseMatrix& P, const Eigen::VectorXd& b,
                                 const std::vector<int>& order, WRule rule, double tol) {
  const auto n = static_cast<int>(A.rows());
  std::vector<int> at(static_cast<std::size_t>(n));  // row -> its place in the order
  for (int k = 0; k < n; ++k) at[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = k;
  std::vector<Eigen::Triplet<double>> lower;
  // In the sweep order: the diagonal, the rows' entries left of it, the sums of those right of it.
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n), u = Eigen::VectorXd::Zero(n), w(n);
  std::vector<std::vector<std::pair<int, double>>> left(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (SparseMatrix::InnerIterator it(P, i); it; ++it) {
      const int r = at[static_cast<std::size_t>(i)], c = at[static_cast<std::size_t>(it.col())];
      if (r == c) d[r] = it.value();
      if (c < r) {
        lower.emplace_back(r, c, it.value());
        left[static_cast<std::size_t>(r)].emplace_back(c, it.value());
      }
      if (c > r) u[r] += it.value();
    }
  for (int r = 0; r < n; ++r) {
    if (!rule.modified) {
      w[r] = d[r] / rule.omega;
      continue;
    }
    double drop = 0;  // row r of M - A: (w_r - d_r) + sum_c (a_rc / w_c) sum_{k right of c} a_ck
    for (const auto& [c, a] : left[static_cast<std::size_t>(r)]) drop += a / w[c] * ((1 - rule.tau) * a + rule.tau * u[c]);
    w[r] = std::max(d[r] - drop, rule.floor * d[r]);
  }
  for (int k = 0; k < n; ++k) lower.emplace_back(k, k, w[k]);
  Eigen::SparseMatrix<double> l1(n, n);
  l1.setFromTriplets(lower.begin(), lower.end());
  const Eigen::SparseMatrix<double> l1t = l1.transpose();
  auto permuted = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd o(n);
    for (int i = 0; i < n; ++i) o[at[static_cast<std::size_t>(i)]] = v[i];
    return o;
  };
  auto back = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd o(n);
    for (int i = 0; i < n; ++i) o[i] = v[at[static_cast<std::size_t>(i)]];
    return o;
  };
  auto precondition = [&](const Eigen::VectorXd& r) {
    const Eigen::VectorXd y = l1.triangularView<Eigen::Lower>().solve(permuted(r));
    const Eigen::VectorXd wy = w.cwiseProduct(y);
    return back(l1t.triangularView<Eigen::Upper>().solve(wy));
  };
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), r = b, z = precondition(r), p = z;
  double rz = r.dot(z);
  for (int it = 1; it < 10000; ++it) {
    const Eigen::VectorXd q = A * p;
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    if (r.norm() <= tol * b.norm()) return it;
    z = precondition(r);
    const double rz_new = r.dot(z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  return -1;
}
}  // namespace

// cg-ssor's four row blocks in two phases (ssor_cg.hpp): blocks 0 and 2 are swept side by
// side, then 1 and 3 with their values. Where the blocks of a phase share no entry, as here,
// that is SSOR of the matrix in the order 0, 2, 1, 3 with nothing dropped: the solver takes
// the iterations of the textbook SSOR-preconditioned CG in that order (within one, for the
// round-off of the other form), and fewer than the same SSOR with the entries between
// neighbouring blocks dropped would need (two blocks with Jacobi between them, the scheme
// before: more iterations, which is what this test would see if a phase read stale values).
TEST(fluid_ppe, ssor_cg_blocks_in_two_phases_are_ssor_of_the_reordered_matrix) {
  const double l0 = 0.01;
  Scene s = block(70, 70, l0, 37);
  PpeSystem sys = assemble(s, l0);
  const int n = static_cast<int>(sys.A.rows());
  ASSERT_GE(n, 2048);  // SsorCg::kParallelRows: four blocks
  // The cut SsorCg makes: block q starts at the first row whose entries begin at or past q/4.
  const int* o = sys.A.outerIndexPtr();
  int start[5] = {0, 0, 0, 0, n};
  for (int q = 1; q < 4; ++q)
    start[q] = static_cast<int>(std::lower_bound(o, o + n, static_cast<long>(sys.A.nonZeros()) * q / 4) - o);
  auto block_of = [&](int row) { return static_cast<int>(std::upper_bound(start, start + 4, row) - start) - 1; };
  for (int i = 0; i < n; ++i)
    for (SparseMatrix::InnerIterator it(sys.A, i); it; ++it) {
      const int bi = block_of(i), bj = block_of(static_cast<int>(it.col()));
      ASSERT_FALSE(bi != bj && bi % 2 == bj % 2) << "blocks of one phase share entries: the scene is too small";
    }
  std::vector<int> phase_order;
  for (const int q : {0, 2, 1, 3})
    for (int i = start[q]; i < start[q + 1]; ++i) phase_order.push_back(i);
  const double tol = 1e-8;
  const ThreadedSolve ssor = solve_on_one_and_two_threads(SolverType::CgSsor, sys, tol);
  EXPECT_LE((sys.b - sys.A * ssor.x).norm(), 1.05 * tol * sys.b.norm());
  const int textbook = textbook_ssor_pcg_iterations(sys.A, sys.A, sys.b, phase_order, WRule{true}, tol);
  EXPECT_NEAR(ssor.stats.iterations, textbook, 1);
  // Classic SSOR (W = D / 1.5) likewise, and the modified diagonal takes fewer iterations: M
  // nearly keeps A's row sums (here 43 against 54).
  SolverParams classic{SolverType::CgSsor, tol, 10000};
  classic.ssor_diagonal = SsorDiagonal::Omega;
  Eigen::VectorXd xc = Eigen::VectorXd::Zero(n);
  const SolveStats sc = make_pressure_solver(classic)->solve(sys.A, sys.b, xc);
  ASSERT_TRUE(sc.converged);
  EXPECT_LE((sys.b - sys.A * xc).norm(), 1.05 * tol * sys.b.norm());
  EXPECT_NEAR(sc.iterations, textbook_ssor_pcg_iterations(sys.A, sys.A, sys.b, phase_order, WRule{false}, tol), 1);
  EXPECT_LT(ssor.stats.iterations, 0.9 * sc.iterations) << "modified " << ssor.stats.iterations << ", classic " << sc.iterations;
  // Two blocks side by side with Jacobi between them: SSOR of A without the entries that join
  // the two halves, in the natural order.
  const int half = static_cast<int>(std::lower_bound(o, o + n, static_cast<long>(sys.A.nonZeros()) / 2) - o);
  std::vector<Eigen::Triplet<double>> kept;
  for (int i = 0; i < n; ++i)
    for (SparseMatrix::InnerIterator it(sys.A, i); it; ++it)
      if ((i < half) == (it.col() < half)) kept.emplace_back(i, static_cast<int>(it.col()), it.value());
  SparseMatrix split(n, n);
  split.setFromTriplets(kept.begin(), kept.end());
  std::vector<int> natural(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) natural[static_cast<std::size_t>(i)] = i;
  const int jacobi_between = textbook_ssor_pcg_iterations(sys.A, split, sys.b, natural, WRule{true}, tol);
  const int one_block = textbook_ssor_pcg_iterations(sys.A, sys.A, sys.b, natural, WRule{true}, tol);
  // (At 0e96d75, two blocks with Jacobi between them, the solver took 65 here: jacobi_between.)
  EXPECT_LT(ssor.stats.iterations, jacobi_between) << "one block in the natural order takes " << one_block;
  // What the two phases cost against one block in the natural order: with classic SSOR a few
  // iterations (54 against 51 here). The modified rule loses more to the phase order (43
  // against 36 here) but still beats classic SSOR in its best, serial order.
  const int classic_one_block = textbook_ssor_pcg_iterations(sys.A, sys.A, sys.b, natural, WRule{false}, tol);
  EXPECT_LE(sc.iterations, classic_one_block + 5) << "classic: two phases against one block in the natural order";
  EXPECT_LT(ssor.stats.iterations, classic_one_block) << "modified in two phases " << ssor.stats.iterations
                                                      << ", modified in one block " << one_block;
}

// cg-ssor's diagonal by dimension: the modified rule in 2D, where its constants were chosen;
// classic SSOR in 3D, where those constants took 7-8 % more iterations than it (a 3D tank and
// a 3D dam break, docs/performance.md). A value set explicitly is kept in either dimension.
TEST(fluid_ppe, ssor_diagonal_default_is_modified_in_2d_and_classic_in_3d) {
  EXPECT_EQ(resolved_ssor_diagonal(SsorDiagonal::Default, 2), SsorDiagonal::Modified);
  EXPECT_EQ(resolved_ssor_diagonal(SsorDiagonal::Default, 3), SsorDiagonal::Omega);
  for (const int d : {2, 3})
    for (const SsorDiagonal set : {SsorDiagonal::Modified, SsorDiagonal::Omega}) EXPECT_EQ(resolved_ssor_diagonal(set, d), set);
  FluidParams fp;
  fp.spacing = 0.01;
  EXPECT_EQ(FluidSolver<2>(fp).params().solver.ssor_diagonal, SsorDiagonal::Modified);
  EXPECT_EQ(FluidSolver<3>(fp).params().solver.ssor_diagonal, SsorDiagonal::Omega);
  fp.solver.ssor_diagonal = SsorDiagonal::Modified;
  EXPECT_EQ(FluidSolver<3>(fp).params().solver.ssor_diagonal, SsorDiagonal::Modified);
}

// Blocks of one phase that share entries (rows in a random order: every block touches every
// other) keep Jacobi between them, behind a barrier: the solve still gives CHOLMOD's solution,
// the same bits on one thread as on two and with either build of the kernels.
TEST(fluid_ppe, ssor_cg_with_coupled_blocks_of_one_phase_still_agrees_with_cholmod) {
  const double l0 = 0.01;
  Scene s = block(50, 50, l0, 41);
  const PpeSystem lattice = assemble(s, l0);
  const int n = static_cast<int>(lattice.A.rows());
  ASSERT_GE(n, 2048);
  std::vector<int> perm(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) perm[static_cast<std::size_t>(i)] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937(43));
  std::vector<Eigen::Triplet<double>> tr;
  for (int i = 0; i < n; ++i)
    for (SparseMatrix::InnerIterator it(lattice.A, i); it; ++it)
      tr.emplace_back(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(it.col())], it.value());
  PpeSystem sys;
  sys.A.resize(n, n);
  sys.A.setFromTriplets(tr.begin(), tr.end());  // rows sorted by column
  sys.b.resize(n);
  for (int i = 0; i < n; ++i) sys.b[perm[static_cast<std::size_t>(i)]] = lattice.b[i];
  const double tol = 1e-10;
  auto chol = make_pressure_solver({SolverType::Cholmod, tol, 1});
  Eigen::VectorXd x_chol = Eigen::VectorXd::Zero(n);
  ASSERT_TRUE(chol->solve(sys.A, sys.b, x_chol).converged);
  const ThreadedSolve ssor = solve_on_one_and_two_threads(SolverType::CgSsor, sys, tol);
  EXPECT_LE((sys.b - sys.A * ssor.x).norm(), 1.05 * tol * sys.b.norm());
  EXPECT_LT((ssor.x - x_chol).norm(), 1e-8 * x_chol.norm());
  if (ssor_vector_kernels_available()) {
    SolverParams p{SolverType::CgSsor, tol, 100000};
    p.vector_kernels = false;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    const SolveStats st = make_pressure_solver(p)->solve(sys.A, sys.b, x);
    EXPECT_EQ(st.iterations, ssor.stats.iterations);
    EXPECT_EQ(0, std::memcmp(x.data(), ssor.x.data(), sizeof(double) * static_cast<std::size_t>(n)));
  }
}

// A matrix the sweeps cannot use (a row whose columns are not in increasing order; never one
// that assemble_ppe makes) goes to the CG-Jacobi fallback: its result bit for bit, and the
// system's solution.
TEST(fluid_ppe, ssor_cg_falls_back_to_jacobi_on_unsorted_rows) {
  const double l0 = 0.01;
  Scene s = block(20, 20, l0, 19);
  PpeSystem sys = assemble(s, l0);
  SparseMatrix A = sys.A;
  const int row = 50;  // swap the first two entries of a row: same matrix, other storage order
  int* inner = A.innerIndexPtr();
  double* val = A.valuePtr();
  const int k = A.outerIndexPtr()[row];
  ASSERT_GT(A.outerIndexPtr()[row + 1] - k, 2);
  std::swap(inner[k], inner[k + 1]);
  std::swap(val[k], val[k + 1]);
  const double tol = 1e-10;
  auto ssor = make_pressure_solver({SolverType::CgSsor, tol, 100000});
  auto jac = make_pressure_solver({SolverType::CgJacobi, tol, 100000});
  Eigen::VectorXd x = Eigen::VectorXd::Zero(A.rows()), xj = x;
  const SolveStats st = ssor->solve(A, sys.b, x);
  const SolveStats sj = jac->solve(A, sys.b, xj);
  ASSERT_TRUE(st.converged);
  EXPECT_EQ(st.iterations, sj.iterations);  // CG-Jacobi's own result, bit for bit
  EXPECT_EQ(x, xj);
  EXPECT_LE((sys.b - sys.A * x).norm(), tol * sys.b.norm());
}
