// Options of the flow solver (the [solver] section of a study), validated once.
#pragma once

#include "core/types.hpp"

namespace wr {

enum class FluxScheme { central, upwind };
enum class FactorizationKind { block, diagonal };  // the implicit operator (factorization.hpp)
enum class Limiter { van_albada, minmod, none };  // MUSCL slope limiter of the upwind scheme
/// The diagonal form's sweeps in double or in single precision (diagonal_factorization.hpp).
enum class SweepPrecision { double_precision, single_precision };

struct SolverOptions {
  FluxScheme scheme = FluxScheme::central;
  FactorizationKind factorization = FactorizationKind::block;
  Limiter limiter = Limiter::van_albada;
  SweepPrecision sweep_precision = SweepPrecision::double_precision;
  bool steady = true;
  int max_iters = 3000;            // steady iterations
  double cfl = 0.0;                // local pseudo-time CFL; 0: the scheme's default (below)
  double k2 = 0.5;                 // 2nd-difference dissipation (shock)
  double k4 = 0.02;                // 4th-difference dissipation (background)
  double implicit_dissipation = 1.0;  // multiplies lambda/2 in the implicit operator
  double martinelli_exponent = 0.5;   // spectral-radius scaling by direction
  int cfl_ramp = 50;               // steady: iterations to ramp the CFL from 1
  int subiterations = 6;           // pseudo-time iterations per physical step
  double residual_drop = 10.0;     // steady: stop after this many orders
  bool impose_symmetry = false;    // steady: the field made mirror-symmetric after each iteration
  bool far_field_wall = false;     // verification: replace the wall by far field
  void validate() const;
  /// The CFL used: cfl, or the scheme's default when cfl is 0 (central 20; upwind 5,
  /// where the factored implicit operator, built for the central scheme, leaves the
  /// pseudo-time iteration unstable above about 10).
  double effective_cfl() const { return cfl > 0.0 ? cfl : scheme == FluxScheme::upwind ? 5.0 : 20.0; }
};

}  // namespace wr
