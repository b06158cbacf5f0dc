// Options of the flow solver (the [solver] section of a study), validated once.
#pragma once

#include "core/types.hpp"

namespace wr {

struct SolverOptions {
  bool steady = true;
  int max_iters = 3000;            // steady iterations
  double cfl = 20.0;               // local pseudo-time CFL
  double k2 = 0.5;                 // 2nd-difference dissipation (shock)
  double k4 = 0.02;                // 4th-difference dissipation (background)
  double implicit_dissipation = 1.0;  // multiplies lambda/2 in the implicit operator
  double martinelli_exponent = 0.5;   // spectral-radius scaling by direction
  int cfl_ramp = 50;               // steady: iterations to ramp the CFL from 1
  int subiterations = 6;           // pseudo-time iterations per physical step
  double residual_drop = 10.0;     // steady: stop after this many orders
  bool far_field_wall = false;     // verification: replace the wall by far field
  void validate() const;
};

}  // namespace wr
