#include "core/flow/block_factorization.hpp"

#include <omp.h>

#include <algorithm>

#include "core/flow/gas.hpp"

namespace wr {

void BlockFactorization::solve(const Grid& grid_, const FlowField& f, const GridFluxes& gf, const Vec3& omega,
                               const std::vector<double>& a, std::vector<State>& rhs) {
  // (aI + L_i) a^-1 (aI + L_j) a^-1 (aI + L_k) dQ = rhs,  in three sweeps.
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double g = gamma_;
  auto q = [&f](int i, int j, int k) -> const State& { return f.q(i, j, k); };
  auto cell = [&f](int i, int j, int k) { return f.cell(i, j, k); };
  auto gfi = [&](const Vec3& w, int i, int j, int k) { return gf.i(grid_, w, i, j, k); };
  auto gfj = [&](const Vec3& w, int i, int j, int k) { return gf.j(grid_, w, i, j, k); };
  const double eimp = 0.5 * options_.implicit_dissipation;

  auto lam_face = [&](const State& qL, const State& qR, const Vec3& S, double sg) {
    return 0.5 * (gas::spectral_radius(qL, S, sg, g) + gas::spectral_radius(qR, S, sg, g));
  };

  const int nmax = std::max(ni, nj);
  const size_t threads = static_cast<size_t>(omp_get_max_threads());
  if (buffers_.size() < threads || buffers_[0].lo.size() < static_cast<size_t>(nmax)) {
    buffers_.resize(std::max(threads, buffers_.size()));
    for (auto& b : buffers_) {
      b.lo.resize(nmax);
      b.di.resize(nmax);
      b.up.resize(nmax);
      b.r.resize(nmax);
      b.periodic.reserve(nmax);
    }
  }
  // Sweep i: periodic lines.
#pragma omp parallel
  {
    LineBuffers& buf = buffers_[static_cast<size_t>(omp_get_thread_num())];
    Block *lo = buf.lo.data(), *di = buf.di.data(), *up = buf.up.data();
    State* r = buf.r.data();
    BlockLineScratch& scratch = buf.periodic;
#pragma omp for schedule(static)
    for (int j = 0; j < nj; ++j)
      for (int k = 0; k < nk; ++k) {
        for (int i = 0; i < ni; ++i) {
          const State& qc = q(i, j, k);
          const State& qm = q(i - 1, j, k);
          const State& qp = q(i + 1, j, k);
          const Vec3& Sm = grid_.face_i(i, j, k);
          const Vec3& Sp = grid_.face_i(i + 1, j, k);
          const double sgm = gfi(omega, i, j, k);
          const double sgp = gfi(omega, i + 1, j, k);
          const double lm = eimp * lam_face(qm, qc, Sm, sgm), lp = eimp * lam_face(qc, qp, Sp, sgp);
          di[i] = 0.5 * gas::flux_jacobian(qc, Sp - Sm, sgp - sgm, g);
          di[i].diagonal().array() += a[cell(i, j, k)] + lm + lp;
          lo[i] = -0.5 * gas::flux_jacobian(qm, Sm, sgm, g);
          lo[i].diagonal().array() -= lm;
          up[i] = 0.5 * gas::flux_jacobian(qp, Sp, sgp, g);
          up[i].diagonal().array() -= lp;
          r[i] = rhs[cell(i, j, k)];
        }
        solve_periodic_block_tridiagonal(ni, lo, di, up, r, scratch);
        for (int i = 0; i < ni; ++i) rhs[cell(i, j, k)] = a[cell(i, j, k)] * r[i];
      }
    // Sweep j: wall to far field.
#pragma omp for schedule(static)
    for (int i = 0; i < ni; ++i)
      for (int k = 0; k < nk; ++k) {
        for (int j = 0; j < nj; ++j) {
          const State& qc = q(i, j, k);
          const Vec3& Sm = grid_.face_j(i, j, k);
          const Vec3& Sp = grid_.face_j(i, j + 1, k);
          const double sgm = gfj(omega, i, j, k);
          const double sgp = gfj(omega, i, j + 1, k);
          const State& qp = q(i, j + 1, k);
          const double lp = eimp * lam_face(qc, qp, Sp, sgp);
          di[j] = 0.5 * gas::flux_jacobian(qc, Sp, sgp, g);
          di[j].diagonal().array() += a[cell(i, j, k)] + lp;
          if (j == 0 && !options_.far_field_wall) {
            di[j] -= gas::wall_flux_jacobian(qc, Sm, sgm, g);
          } else {
            const State& qm = q(i, j - 1, k);
            const double lm = eimp * lam_face(qm, qc, Sm, sgm);
            di[j] -= 0.5 * gas::flux_jacobian(qc, Sm, sgm, g);
            di[j].diagonal().array() += lm;
            lo[j] = -0.5 * gas::flux_jacobian(qm, Sm, sgm, g);
            lo[j].diagonal().array() -= lm;
          }
          if (j + 1 < nj) {
            up[j] = 0.5 * gas::flux_jacobian(qp, Sp, sgp, g);
            up[j].diagonal().array() -= lp;
          }
          r[j] = rhs[cell(i, j, k)];
        }
        solve_block_tridiagonal(nj, lo, di, up, r);
        for (int j = 0; j < nj; ++j) rhs[cell(i, j, k)] = a[cell(i, j, k)] * r[j];
      }
    solve_conical_layer(grid_, f, gf, omega, a, rhs);
  }
}

}  // namespace wr
