// Pressure Poisson system: symmetric, positive definite, and the solvers agree.
#include "scour/fluid/fluid_solver.hpp"
#include "scour/fluid/kernel.hpp"
#include "scour/fluid/neighbour_grid.hpp"
#include "scour/fluid/ppe.hpp"
#include "scour/fluid/pressure_solver.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <random>

using namespace scour::fluid;

namespace {

struct Scene {
  std::vector<Vec<2>> x;
  std::vector<std::uint8_t> unknown, dirichlet;
  std::vector<double> density, pnd;
};

// A perturbed block of water whose top row is free surface (Dirichlet).
Scene block(int nx, int ny, double l0, unsigned seed, bool with_surface = true) {
  Scene s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.1 * l0, 0.1 * l0);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      s.x.emplace_back(i * l0 + jitter(rng), j * l0 + jitter(rng));
      const bool top = with_surface && j == ny - 1;
      s.unknown.push_back(top ? 0 : 1);
      s.dirichlet.push_back(top ? 1 : 0);
      s.density.push_back(1000.0);
    }
  return s;
}

PpeSystem assemble(Scene& s, double l0) {
  NeighbourGrid<2> g;
  Vec<2> lo(-1, -1), hi(1, 1);
  g.build(std::span<const Vec<2>>(s.x), 3.6 * l0, lo, hi);
  const auto ref = lattice_reference<2>(2.1 * l0, l0);
  const auto lap = lattice_reference<2>(3.1 * l0, l0);
  s.pnd.assign(s.x.size(), 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.97, 1.03);
  for (auto& n : s.pnd) n = ref.n0 * u(rng);
  PpeInput in;
  in.re = 3.1 * l0;
  in.n0_lap = lap.n0;
  in.lambda = lap.lambda;
  in.n0_source = ref.n0;
  in.dt = 1e-3;
  in.l0 = l0;
  PpeSystem sys;
  assemble_ppe<2>(s.x, g.list(), s.unknown, s.dirichlet, s.density, s.pnd, {}, in, sys);
  return sys;
}

// Three blocks side by side, in index order: a's (no free surface), b's (its top row free
// surface) shifted right by b_shift, c's (none) by c_shift. first_b, first_c: their first
// particles.
struct ThreeBlocks {
  Scene s;
  std::size_t first_b = 0, first_c = 0;
};
ThreeBlocks three_blocks(Scene a, const Scene& b, double b_shift, const Scene& c, double c_shift) {
  ThreeBlocks t{std::move(a)};
  t.first_b = t.s.x.size();
  t.first_c = t.first_b + b.x.size();
  for (const Scene* part : {&b, &c})
    for (std::size_t i = 0; i < part->x.size(); ++i) {
      t.s.x.push_back(part->x[i] + Vec<2>(part == &b ? b_shift : c_shift, 0.0));
      t.s.unknown.push_back(part->unknown[i]);
      t.s.dirichlet.push_back(part->dirichlet[i]);
      t.s.density.push_back(part->density[i]);
    }
  return t;
}

// The particles whose rows are pinned: the identity row with a zero source.
std::vector<std::size_t> pinned_particles(const PpeSystem& sys, std::size_t particles) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < particles; ++i) {
    const int k = sys.unknown_of[i];
    if (k < 0 || sys.b[k] != 0.0) continue;
    bool identity = true;
    for (SparseMatrix::InnerIterator it(sys.A, k); it; ++it)
      if (it.col() != k && it.value() != 0.0) identity = false;
    if (identity) rows.push_back(i);
  }
  return rows;
}


// Solves sys with a solver of the given type on one and on two OpenMP threads: converged both
// times, the same iterations and the same bits. Returns the one-thread result.
struct ThreadedSolve {
  SolveStats stats;
  Eigen::VectorXd x;
};
ThreadedSolve solve_on_one_and_two_threads(SolverType type, const PpeSystem& sys, double tol) {
  const int saved = omp_get_max_threads();
  ThreadedSolve first;
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    auto solver = make_pressure_solver({type, tol, 100000});
    Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.A.rows());
    const SolveStats st = solver->solve(sys.A, sys.b, x);
    EXPECT_TRUE(st.converged) << threads << " threads";
    if (threads == 1) {
      first = {st, x};
    } else {
      EXPECT_EQ(st.iterations, first.stats.iterations);
      EXPECT_EQ(x, first.x);
    }
  }
  omp_set_num_threads(saved);
  return first;
}
}  // namespace

TEST(fluid_ppe, matrix_is_symmetric_positive_definite) {
  const double l0 = 0.01;
  Scene s = block(12, 10, l0, 3);
  PpeSystem sys = assemble(s, l0);
  ASSERT_EQ(sys.A.rows(), 12 * 9);
  const Eigen::MatrixXd A(sys.A);
  EXPECT_LT((A - A.transpose()).norm(), 1e-12 * A.norm());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  EXPECT_EQ(sys.pinned_clusters, 0);
}

TEST(fluid_ppe, isolated_cluster_is_pinned_and_system_stays_definite) {
  const double l0 = 0.01;
  Scene s = block(8, 8, l0, 4, /*with_surface=*/false);  // no Dirichlet particle at all
  PpeSystem sys = assemble(s, l0);
  EXPECT_EQ(sys.pinned_clusters, 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{Eigen::MatrixXd(sys.A)};
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  // The pinned system still solves.
  auto solver = make_pressure_solver({SolverType::CgIncompleteCholesky, 1e-10, 5000});
  sys.x.setZero(sys.A.rows());
  const SolveStats st = solver->solve(sys.A, sys.b, sys.x);
  EXPECT_TRUE(st.converged);
}

// Three blocks far apart: only the two with no free surface are pinned, each at its lowest
// unknown, and the anchored block keeps every row.
TEST(fluid_ppe, only_clusters_without_dirichlet_are_pinned) {
  const double l0 = 0.01;
  // 20 and 40 spacings to the right.
  ThreeBlocks t = three_blocks(block(6, 6, l0, 2, /*with_surface=*/false), block(6, 6, l0, 3, /*with_surface=*/true),
                               0.2, block(5, 5, l0, 4, /*with_surface=*/false), 0.4);
  PpeSystem sys = assemble(t.s, l0);
  EXPECT_EQ(sys.pinned_clusters, 2);
  // Any unknown other than the pinned ones has neighbours.
  const std::vector<std::size_t> rows = pinned_particles(sys, t.s.x.size());
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], 0u);         // the lowest unknown of the first block
  EXPECT_EQ(rows[1], t.first_c);  // and of the third; none of the anchored block
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig{Eigen::MatrixXd(sys.A)};
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

// The component pass first sweeps from the last row to the first, marking each row with a
// marked neighbour: enough where the free surface is on top, as the rows above a row come
// after it. Here the middle block's free surface is its bottom row (its first rows): the sweep
// marks only the rows near it, and the breadth-first spread from the rows it left must mark
// the rest. Only the blocks with no free surface may be pinned, at their lowest rows, and the
// system must be the same, bit for bit, on one, two and three threads.
TEST(fluid_ppe, component_pass_reaches_rows_below_which_the_surface_lies) {
  const double l0 = 0.01;
  Scene bottom = block(40, 45, l0, 12, /*with_surface=*/false);
  for (std::size_t i = 0; i < 40; ++i) {  // the first row (j = 0) is free surface
    bottom.unknown[i] = 0;
    bottom.dirichlet[i] = 1;
  }
  // Each 6 and 5 spacings clear of the block before it.
  ThreeBlocks t = three_blocks(block(40, 30, l0, 11, /*with_surface=*/false), bottom, 0.45,
                               block(8, 8, l0, 13, /*with_surface=*/false), 0.9);
  const int saved = omp_get_max_threads();
  std::vector<PpeSystem> systems;
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    Scene copy = t.s;
    systems.push_back(assemble(copy, l0));
  }
  omp_set_num_threads(saved);
  const PpeSystem& one = systems.front();
  for (const PpeSystem& sys : systems) {
    EXPECT_EQ(sys.pinned_clusters, 2);
    const std::vector<std::size_t> rows = pinned_particles(sys, t.s.x.size());
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_EQ(rows[0], 0u);         // the lowest unknown of the first block
    EXPECT_EQ(rows[1], t.first_c);  // and of the last; none of the middle block
    ASSERT_EQ(sys.A.nonZeros(), one.A.nonZeros());
    EXPECT_EQ(0, std::memcmp(sys.A.valuePtr(), one.A.valuePtr(), sizeof(double) * static_cast<std::size_t>(one.A.nonZeros())));
    EXPECT_EQ(0, std::memcmp(sys.A.innerIndexPtr(), one.A.innerIndexPtr(), sizeof(int) * static_cast<std::size_t>(one.A.nonZeros())));
    EXPECT_EQ(sys.b, one.b);
  }
}

TEST(fluid_ppe, cholmod_and_cg_agree) {
  const double l0 = 0.01;
  Scene s = block(30, 25, l0, 5);
  PpeSystem sys = assemble(s, l0);
  const double tol = 1e-10;
  Eigen::VectorXd x_chol = Eigen::VectorXd::Zero(sys.A.rows());
  Eigen::VectorXd x_ic = x_chol, x_jac = x_chol;
  auto chol = make_pressure_solver({SolverType::Cholmod, tol, 1});
  auto ic = make_pressure_solver({SolverType::CgIncompleteCholesky, tol, 10000});
  auto jac = make_pressure_solver({SolverType::CgJacobi, tol, 10000});
  ASSERT_TRUE(chol->solve(sys.A, sys.b, x_chol).converged);
  const SolveStats s_ic = ic->solve(sys.A, sys.b, x_ic);
  const SolveStats s_jac = jac->solve(sys.A, sys.b, x_jac);
  ASSERT_TRUE(s_ic.converged);
  ASSERT_TRUE(s_jac.converged);
  EXPECT_LT((x_ic - x_chol).norm(), 1e-7 * x_chol.norm());
  EXPECT_LT((x_jac - x_chol).norm(), 1e-7 * x_chol.norm());
  EXPECT_LT((sys.A * x_chol - sys.b).norm(), 1e-10 * sys.b.norm());
  // Multigrid-preconditioned CG: the same solution in far fewer iterations than Jacobi.
  auto amg = make_pressure_solver({SolverType::CgAmg, tol, 10000});
  Eigen::VectorXd x_amg = Eigen::VectorXd::Zero(sys.A.rows());
  const SolveStats s_amg = amg->solve(sys.A, sys.b, x_amg);
  ASSERT_TRUE(s_amg.converged);
  EXPECT_LT((x_amg - x_chol).norm(), 1e-7 * x_chol.norm());
  EXPECT_LT(s_amg.iterations, s_jac.iterations / 2);
  // A warm start from the solution takes (almost) no iterations.
  Eigen::VectorXd warm = x_chol;
  const SolveStats s_warm = jac->solve(sys.A, sys.b, warm);
  EXPECT_LT(s_warm.iterations, s_jac.iterations / 4 + 1);
}

// solver.type = auto: a system below kAutoAmgUnknowns goes to CG-SSOR, bit for bit, and is
// never a probe.
TEST(fluid_ppe, auto_solver_sends_small_systems_to_ssor) {
  const double l0 = 0.01;
  Scene s = block(40, 40, l0, 3);  // 1 560 unknowns
  PpeSystem sys = assemble(s, l0);
  ASSERT_LT(sys.A.rows(), kAutoAmgUnknowns);
  auto automatic = make_pressure_solver({SolverType::Auto, 1e-8, 10000});
  auto ssor = make_pressure_solver({SolverType::CgSsor, 1e-8, 10000});
  for (int k = 0; k < 3; ++k) {
    Eigen::VectorXd xa = Eigen::VectorXd::Zero(sys.A.rows()), xe = xa;
    const SolveStats sa = automatic->solve(sys.A, sys.b, xa), se = ssor->solve(sys.A, sys.b, xe);
    ASSERT_TRUE(sa.converged);
    EXPECT_EQ(sa.solver, "cg-ssor");
    EXPECT_FALSE(sa.probe);
    EXPECT_EQ(sa.iterations, se.iterations);
    EXPECT_EQ(xa, xe);
  }
  EXPECT_EQ(automatic->memory().choice, 0);  // small systems never probe
}

// Large systems: auto probes the first, taking the solution (bit for bit) and the iterations of
// the solver that auto_prefers_amg names from the two solvers' iterations from the same warm
// start; then that solver alone, until kAutoProbeEvery large systems since the probe. A square
// block goes to CG-SSOR, a deep narrow column, free only at its top, to CG-AMG (8 x 2000
// particles: 262 against 47 iterations from zero; SSOR's iterations grow with the distance in
// particles to the free surface, the multigrid's hardly. With classic SSOR's W = D / 1.5 an
// 8 x 600 column was enough: 144 against 28; the modified W takes 97 there, which auto's rule
// prices below CG-AMG's 28).
TEST(fluid_ppe, auto_solver_probes_large_systems_and_keeps_the_cheaper_solver) {
  struct Shape {
    int nx, ny;
    double l0;
    const char* expected;
  };
  for (const Shape sh : {Shape{80, 80, 0.01, "cg-ssor"}, Shape{8, 2000, 0.0016, "cg-amg"}}) {
    Scene s = block(sh.nx, sh.ny, sh.l0, 3);
    PpeSystem sys = assemble(s, sh.l0);
    ASSERT_GE(sys.A.rows(), kAutoAmgUnknowns);
    auto automatic = make_pressure_solver({SolverType::Auto, 1e-8, 10000});
    auto ssor = make_pressure_solver({SolverType::CgSsor, 1e-8, 10000});
    auto amg = make_pressure_solver({SolverType::CgAmg, 1e-8, 10000});
    const Eigen::VectorXd start = Eigen::VectorXd::Zero(sys.A.rows());
    Eigen::VectorXd xa = start, xs = start, xm = start;
    const SolveStats sa = automatic->solve(sys.A, sys.b, xa);
    const SolveStats ss = ssor->solve(sys.A, sys.b, xs), sm = amg->solve(sys.A, sys.b, xm);
    ASSERT_TRUE(sa.converged && ss.converged && sm.converged);
    const bool to_amg = auto_prefers_amg(ss.iterations, sm.iterations);
    EXPECT_STREQ(to_amg ? "cg-amg" : "cg-ssor", sh.expected)
        << sh.nx << " x " << sh.ny << ": cg-ssor " << ss.iterations << ", cg-amg " << sm.iterations << " iterations";
    EXPECT_TRUE(sa.probe);
    EXPECT_EQ(sa.solver, to_amg ? "cg-amg" : "cg-ssor");
    EXPECT_EQ(sa.iterations, to_amg ? sm.iterations : ss.iterations);
    EXPECT_EQ(xa, to_amg ? xm : xs);
    EXPECT_EQ(automatic->memory().choice, to_amg ? 2 : 1);
    EXPECT_EQ(automatic->memory().since_probe, 1);

    // The next solves: the chosen solver alone, from any warm start (here half the solution).
    PressureSolver& chosen = to_amg ? *amg : *ssor;
    Eigen::VectorXd warm = 0.5 * xs;
    for (int k = 2; k <= 3; ++k) {
      Eigen::VectorXd xa2 = warm, xe2 = warm;
      const SolveStats a2 = automatic->solve(sys.A, sys.b, xa2), e2 = chosen.solve(sys.A, sys.b, xe2);
      EXPECT_FALSE(a2.probe);
      EXPECT_EQ(a2.solver, chosen.name());
      EXPECT_EQ(a2.iterations, e2.iterations);
      EXPECT_EQ(xa2, xe2);
      EXPECT_EQ(automatic->memory().since_probe, k);
    }
    // The count near its end (as a resumed run would restore it): one more solve without a
    // probe, then kAutoProbeEvery large solves since the probe, and the next one probes again.
    automatic->restore({automatic->memory().choice, kAutoProbeEvery - 1});
    Eigen::VectorXd xa3 = warm;
    EXPECT_FALSE(automatic->solve(sys.A, sys.b, xa3).probe);
    EXPECT_EQ(automatic->memory().since_probe, kAutoProbeEvery);
    xa3 = warm;
    EXPECT_TRUE(automatic->solve(sys.A, sys.b, xa3).probe);
    EXPECT_EQ(automatic->memory().since_probe, 1);

    // A resumed run: a fresh auto given this one's memory solves as this one does, no probe.
    auto resumed = make_pressure_solver({SolverType::Auto, 1e-8, 10000});
    resumed->restore(automatic->memory());
    Eigen::VectorXd xr = warm, xo = warm;
    const SolveStats r = resumed->solve(sys.A, sys.b, xr), o = automatic->solve(sys.A, sys.b, xo);
    EXPECT_FALSE(r.probe);
    EXPECT_EQ(r.solver, o.solver);
    EXPECT_EQ(xr, xo);
  }
}

TEST(fluid_ppe, auto_solver_rejects_a_memory_no_solve_could_leave) {
  auto automatic = make_pressure_solver({SolverType::Auto, 1e-8, 100});
  for (const SolverMemory bad : {SolverMemory{3, 1}, SolverMemory{-1, 1}, SolverMemory{1, 0}, SolverMemory{0, 5},
                                 SolverMemory{2, kAutoProbeEvery + 1}, SolverMemory{1, -2}})
    EXPECT_THROW(automatic->restore(bad), std::invalid_argument) << bad.choice << " " << bad.since_probe;
  EXPECT_NO_THROW(automatic->restore({2, kAutoProbeEvery}));
  EXPECT_NO_THROW(automatic->restore({0, 0}));
  // A fixed solver has no memory and ignores one (a run resumed with another solver.type).
  auto ssor = make_pressure_solver({SolverType::CgSsor, 1e-8, 100});
  EXPECT_NO_THROW(ssor->restore({2, 7}));
  EXPECT_EQ(ssor->memory().choice, 0);
}

// A system large enough for the multigrid's hybrid sweeps (two row blocks on the fine level,
// kParallelRows) and the half-work pre-smoothing on every level: CG-AMG still gives CHOLMOD's
// solution, in far fewer iterations than CG-Jacobi, and the same bits on one thread as on two.
TEST(fluid_ppe, multigrid_on_a_large_system_agrees_with_cholmod_at_any_thread_count) {
  const double l0 = 0.01;
  Scene s = block(90, 80, l0, 9);
  PpeSystem sys = assemble(s, l0);
  ASSERT_GT(sys.A.rows(), 4000);  // AmgCg::kParallelRows
  auto chol = make_pressure_solver({SolverType::Cholmod, 1e-10, 1});
  Eigen::VectorXd x_chol = Eigen::VectorXd::Zero(sys.A.rows());
  ASSERT_TRUE(chol->solve(sys.A, sys.b, x_chol).converged);
  auto jac = make_pressure_solver({SolverType::CgJacobi, 1e-10, 100000});
  Eigen::VectorXd x_jac = Eigen::VectorXd::Zero(sys.A.rows());
  const SolveStats s_jac = jac->solve(sys.A, sys.b, x_jac);
  const ThreadedSolve amg = solve_on_one_and_two_threads(SolverType::CgAmg, sys, 1e-10);
  EXPECT_LT((amg.x - x_chol).norm(), 1e-8 * x_chol.norm());
  EXPECT_LT(amg.stats.iterations, s_jac.iterations / 4) << amg.stats.iterations << " against " << s_jac.iterations;
}

// One name per solver type, the one case files use: it maps back to the type, and it is what
// the solver made for that type calls itself (the summary reports it).
TEST(fluid_ppe, solver_type_names_round_trip_and_match_the_solvers) {
  for (const SolverType t : {SolverType::CgIncompleteCholesky, SolverType::CgJacobi, SolverType::Cholmod,
                             SolverType::CgAmg, SolverType::CgSsor, SolverType::Auto}) {
    const std::string_view name = solver_type_name(t);
    EXPECT_EQ(solver_type_from_name(name), t) << name;
    EXPECT_EQ(make_pressure_solver({t, 1e-8, 10})->name(), name);
  }
  EXPECT_FALSE(solver_type_from_name("magic").has_value());
}

TEST(fluid_ppe, solver_parameters_are_validated) {
  EXPECT_THROW(make_pressure_solver({SolverType::CgJacobi, 0.0, 10}), std::invalid_argument);
  EXPECT_THROW(make_pressure_solver({SolverType::CgJacobi, 1e-8, 0}), std::invalid_argument);
}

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
