// The implicit operator of a pseudo-time iteration in approximately factored
// form, (aI + L_i) a^-1 (aI + L_j) a^-1 (aI + L_k) dQ = rhs, solved in three
// sweeps.  `a` is V / dtau (+ the BDF term) per cell.  Two forms
// (solver.factorization):
//
//   BlockFactorization (block_factorization)       Beam-Warming: 5 x 5 block
//                                                  tridiagonal lines ("block")
//   DiagonalFactorization (diagonal_factorization)  Pulliam-Chaussee: scalar
//                                                  tridiagonal lines per wave,
//                                                  eigenvector transforms
//                                                  between sweeps ("diagonal")
//
// The operator only steers the iteration: a converged steady state, or a
// converged dual-time step, is the residual's and not the operator's.  Both
// share the conical layer's k sweep: one cell, so a pointwise 5 x 5 block with
// the frame-source Jacobian.
#pragma once

#include <memory>
#include <vector>

#include "core/flow/field.hpp"
#include "core/flow/solver_options.hpp"

namespace wr {

class Factorization {
 public:
  virtual ~Factorization() = default;
  /// The form of options.factorization.
  static std::unique_ptr<Factorization> make(const SolverOptions& options, double gamma);

  /// Overwrites `rhs` (interior cells) with dQ; or, given `add_to` (the field that
  /// `field` is), adds dQ to its interior cells instead, rhs left as scratch (the
  /// diagonal form in its last sweep's scatter: one pass over the cells fewer).
  /// Allocates only when the thread count or the line length grows.
  virtual void solve(const Grid& grid, const FlowField& field, const GridFluxes& gf,
                     const Vec3& omega, const std::vector<double>& a, std::vector<State>& rhs,
                     FlowField* add_to = nullptr) = 0;

 protected:
  /// field += dq in every interior cell (rows shared between the threads).
  static void add_increment(const std::vector<State>& dq, FlowField& field);
  Factorization(const SolverOptions& options, double gamma) : options_(options), gamma_(gamma) {}
  /// Sweep k of the conical layer: (aI + dF/dQ(dS_k) + V [omega x]) dQ = rhs, in
  /// place, cell by cell.  A work-shared loop: call it inside a parallel region.
  void solve_conical_layer(const Grid& grid, const FlowField& field, const GridFluxes& gf,
                           const Vec3& omega, const std::vector<double>& a,
                           std::vector<State>& rhs) const;

  SolverOptions options_;
  double gamma_;
};

}  // namespace wr
