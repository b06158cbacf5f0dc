#include "core/flow/central_residual.hpp"

#include <algorithm>
#include <cmath>

#include "core/flow/gas.hpp"

namespace wr {

namespace {

// Dissipated vector: [rho, rho u, rho H] keeps total enthalpy uniform.
inline State diss_vector(const State& q, double p) {
  State w = q;
  w[4] += p;
  return w;
}

inline double sensor(double pm, double p0, double pp) {
  return std::abs(pp - 2.0 * p0 + pm) / (pp + 2.0 * p0 + pm);
}

}  // namespace

void CentralResidual::evaluate(const Grid& grid_, const FlowField& f, const GridFluxes& gf, const Vec3& omega,
                               std::vector<State>& R) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double g = gamma_;
  const std::vector<State>& q_ = f.data();
  auto idx = [&f](int i, int j, int k) { return f.idx(i, j, k); };
  auto cell = [&f](int i, int j, int k) { return f.cell(i, j, k); };

  cell_terms(grid_, f, gf, omega, true);
  auto scaled_i = [&](long c) { return scaled_i_[c]; };
  auto scaled_j = [&](long c) { return scaled_j_[c]; };

  auto face_flux = [&](const State& qLL, const State& qL, const State& qR, const State& qRR, double pLL,
                       double pL, double pR, double pRR, double lamf, const Vec3& S, double sg, double nuL,
                       double nuR) -> State {
    State fl = 0.5 * (gas::flux(qL, S, sg, g) + gas::flux(qR, S, sg, g));
    const double eps2 = options_.k2 * lamf * std::max(nuL, nuR);
    const double eps4 = std::max(0.0, options_.k4 * lamf - eps2);
    const State wLL = diss_vector(qLL, pLL), wL = diss_vector(qL, pL), wR = diss_vector(qR, pR),
                wRR = diss_vector(qRR, pRR);
    fl -= eps2 * (wR - wL) - eps4 * (wRR - 3.0 * wR + 3.0 * wL - wLL);
    return fl;
  };

  // i faces: lines of constant (j, k).
#pragma omp parallel for schedule(static)
  for (int j = 0; j < nj; ++j)
    for (int k = 0; k < nk; ++k) {
      for (int i = 0; i < ni; ++i) R[cell(i, j, k)].setZero();
      for (int fc = 0; fc < ni; ++fc) {
        const long LL = idx(fc - 2, j, k), L = idx(fc - 1, j, k), Rr = idx(fc, j, k), RR = idx(fc + 1, j, k);
        const double nuL = sensor(p_[LL], p_[L], p_[Rr]);
        const double nuR = sensor(p_[L], p_[Rr], p_[RR]);
        const double lamf = 0.5 * (scaled_i(L) + scaled_i(Rr));
        const Vec3& S = grid_.face_i(fc, j, k);
        const double sg = gf.i(grid_, omega, fc, j, k);
        const State F = face_flux(q_[LL], q_[L], q_[Rr], q_[RR], p_[LL], p_[L], p_[Rr], p_[RR], lamf, S, sg,
                                  nuL, nuR);
        R[cell(grid_.wrap(fc - 1), j, k)] += F;
        R[cell(fc, j, k)] -= F;
      }
    }
  // j faces: lines of constant (i, k).
#pragma omp parallel for schedule(static)
  for (int i = 0; i < ni; ++i)
    for (int k = 0; k < nk; ++k) {
      const Vec3& Sw = grid_.face_j(i, 0, k);
      const double sgw = gf.j(grid_, omega, i, 0, k);
      if (options_.far_field_wall) {
        // Verification mode: the wall face is a far-field face like the outer one.
        const long LL = idx(i, -2, k), L = idx(i, -1, k), Rr = idx(i, 0, k), RR = idx(i, 1, k);
        const double lamf = scaled_j(Rr);
        const State F = face_flux(q_[LL], q_[L], q_[Rr], q_[RR], p_[LL], p_[L], p_[Rr], p_[RR], lamf, Sw,
                                  sgw, 0.0, 0.0);
        R[cell(i, 0, k)] -= F;
      } else {
        add_wall_face(grid_, f, gf, omega, i, k, R);
      }
      for (int fc = 1; fc <= nj; ++fc) {
        const long LL = idx(i, fc - 2, k), L = idx(i, fc - 1, k), Rr = idx(i, fc, k), RR = idx(i, fc + 1, k);
        const double nuL = fc - 1 >= 1 ? sensor(p_[LL], p_[L], p_[Rr]) : 0.0;
        const double nuR = fc <= nj - 2 ? sensor(p_[L], p_[Rr], p_[RR]) : 0.0;
        const double lamf = fc < nj ? 0.5 * (scaled_j(L) + scaled_j(Rr)) : scaled_j(L);
        const Vec3& S = grid_.face_j(i, fc, k);
        const double sg = gf.j(grid_, omega, i, fc, k);
        // Near the wall the 4th difference reaches the mirrored ghost; that is intended.
        const State F = face_flux(q_[LL], q_[L], q_[Rr], q_[RR], p_[LL], p_[L], p_[Rr], p_[RR], lamf, S, sg,
                                  nuL, nuR);
        R[cell(i, fc - 1, k)] += F;
        if (fc < nj) R[cell(i, fc, k)] -= F;
      }
    }
  add_conical_faces_and_source(grid_, f, gf, omega, R);
}

}  // namespace wr
