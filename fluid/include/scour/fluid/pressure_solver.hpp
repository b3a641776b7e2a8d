#pragma once
// Linear solvers for the pressure Poisson equation behind one interface (DESIGN.md).
#include "scour/fluid/ppe.hpp"

#include <memory>
#include <optional>
#include <string_view>

namespace scour::fluid {

// Auto: CG-SSOR below kAutoAmgUnknowns unknowns, CG-AMG from there on (chosen per solve;
// docs/performance.md "Pressure solver by size" has the measurements behind the threshold).
enum class SolverType { CgIncompleteCholesky, CgJacobi, Cholmod, CgAmg, CgSsor, Auto };
inline constexpr long kAutoAmgUnknowns = 4000;

// The name of each type in case files (solver.type) and summaries, and back (nullopt for a
// name that is none of them).
std::string_view solver_type_name(SolverType t);
std::optional<SolverType> solver_type_from_name(std::string_view name);

struct SolverParams {
  SolverType type = SolverType::Auto;
  double tolerance = 1e-8;  // relative residual |b - Ax| / |b|
  int max_iterations = 2000;
  // cg-ssor: run its sweeps on AVX2 + FMA where the CPU has them. The results are the same
  // bit for bit either way; false is for checking exactly that.
  bool vector_kernels = true;
};

struct SolveStats {
  int iterations = 0;
  double residual = 0;  // relative
  bool converged = true;
};

class PressureSolver {
 public:
  virtual ~PressureSolver() = default;
  // Solves A x = b; x holds the warm start on entry (iterative solvers) and the result on exit.
  virtual SolveStats solve(const SparseMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x) = 0;
  virtual std::string_view name() const = 0;
};

std::unique_ptr<PressureSolver> make_pressure_solver(const SolverParams& p);

// Whether this build and CPU run cg-ssor's sweeps on AVX2 + FMA (SolverParams::vector_kernels).
bool ssor_vector_kernels_available();

}  // namespace scour::fluid
