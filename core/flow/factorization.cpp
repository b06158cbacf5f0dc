#include "core/flow/factorization.hpp"

#include "core/flow/block_factorization.hpp"
#include "core/flow/block_tridiagonal.hpp"
#include "core/flow/diagonal_factorization.hpp"
#include "core/flow/gas.hpp"

namespace wr {

std::unique_ptr<Factorization> Factorization::make(const SolverOptions& options, double gamma) {
  if (options.factorization == FactorizationKind::diagonal)
    return std::make_unique<DiagonalFactorization>(options, gamma);
  return std::make_unique<BlockFactorization>(options, gamma);
}

void Factorization::solve_conical_layer(const Grid& grid, const FlowField& f, const GridFluxes& gf,
                                        const Vec3& omega, const std::vector<double>& a,
                                        std::vector<State>& rhs) const {
  const int ni = grid.ni(), nj = grid.nj(), nk = grid.nk();
#pragma omp for schedule(static)
  for (int j = 0; j < nj; ++j)
    for (int k = 0; k < nk; ++k)
      for (int i = 0; i < ni; ++i) {
        const State& qc = f.q(i, j, k);
        const Vec3 dS = grid.face_k(i, j, k + 1) - grid.face_k(i, j, k);
        const double dsg = gf.k(grid, omega, i, j, k + 1) - gf.k(grid, omega, i, j, k);
        Block D = gas::flux_jacobian(qc, dS, dsg, gamma_);
        const double V = grid.volume(i, j, k);
        // Frame source Jacobian: V [omega x] on the momentum rows.
        D(2, 3) -= V * omega.x();
        D(3, 2) += V * omega.x();
        const long c = f.cell(i, j, k);
        D.diagonal().array() += a[c];
        BlockFactor lu;
        lu.factor(D);
        lu.solve(rhs[c]);
      }
}

}  // namespace wr
