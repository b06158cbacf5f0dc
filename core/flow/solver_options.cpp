#include "core/flow/solver_options.hpp"

#include <string>

namespace wr {

void SolverOptions::validate() const {
  if (max_iters < 1) throw InputError("solver.max_iters", "must be >= 1, got " + std::to_string(max_iters));
  if (!(cfl >= 0.0 && cfl <= 1e4))
    throw InputError("solver.cfl", "must lie in (0, 1e4] (0: the scheme's default), got " + std::to_string(cfl));
  if (!(k2 >= 0.0 && k2 <= 2.0)) throw InputError("solver.k2", "must lie in [0, 2], got " + std::to_string(k2));
  if (!(k4 >= 0.0 && k4 <= 0.2)) throw InputError("solver.k4", "must lie in [0, 0.2], got " + std::to_string(k4));
  if (subiterations < 1 || subiterations > 100)
    throw InputError("solver.subiterations", "must lie in [1, 100], got " + std::to_string(subiterations));
  if (!(residual_drop > 0.0 && residual_drop < 16.0))
    throw InputError("solver.residual_drop", "must lie in (0, 16), got " + std::to_string(residual_drop));
  if (!(implicit_dissipation >= 0.0 && implicit_dissipation <= 10.0))
    throw InputError("solver.implicit_dissipation", "must lie in [0, 10], got " + std::to_string(implicit_dissipation));
  if (!(martinelli_exponent >= 0.0 && martinelli_exponent <= 1.0))
    throw InputError("solver.martinelli_exponent", "must lie in [0, 1], got " + std::to_string(martinelli_exponent));
  if (cfl_ramp < 0 || cfl_ramp > 100000)
    throw InputError("solver.cfl_ramp", "must lie in [0, 100000] iterations, got " + std::to_string(cfl_ramp));
  if (sweep_precision == SweepPrecision::single_precision &&
      factorization != FactorizationKind::diagonal)
    throw InputError(
        "solver.sweep_precision",
        "\"single\" applies to the diagonal form only: set solver.factorization = \"diagonal\"");
}

}  // namespace wr
