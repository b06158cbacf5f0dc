#include "core/flow/upwind_residual.hpp"

#include <algorithm>
#include <cmath>

#include "core/flow/gas.hpp"

namespace wr {

namespace {

// Primitive variables (rho, u, v, w, p) of a conserved state.
inline State primitive(const State& q, double g) {
  State w;
  w[0] = q[0];
  w.segment<3>(1) = q.segment<3>(1) / q[0];
  w[4] = gas::pressure(q, g);
  return w;
}

// Roe's flux from the primitive face states.
State roe_from_primitive(const State& wL, const State& wR, const Vec3& S, double sg, double g) {
  const double A = S.norm();
  const Vec3 n = S / A;
  const double vg = sg / A;
  const double rL = wL[0], rR = wR[0], pL = wL[4], pR = wR[4];
  const Vec3 uL = wL.segment<3>(1), uR = wR.segment<3>(1);
  const double HL = g / (g - 1.0) * pL / rL + 0.5 * uL.squaredNorm();
  const double HR = g / (g - 1.0) * pR / rR + 0.5 * uR.squaredNorm();
  // Physical fluxes (moving face: relative normal velocity, pressure work on u . S).
  auto phys = [&](double r, const Vec3& u, double p, double H) {
    const double Un = u.dot(S), Ur = Un - sg;
    State f;
    f[0] = r * Ur;
    f.segment<3>(1) = r * u * Ur + p * S;
    f[4] = r * H * Ur + p * sg;  // (rho E + p) Ur + p sg = rho E Ur + p Un
    return f;
  };
  const State FL = phys(rL, uL, pL, HL), FR = phys(rR, uR, pR, HR);
  // Roe averages.
  const double sL = std::sqrt(rL), sR = std::sqrt(rR), wsum = sL + sR;
  const double rho = sL * sR;
  const Vec3 u = (sL * uL + sR * uR) / wsum;
  const double H = (sL * HL + sR * HR) / wsum;
  const double c2 = std::max((g - 1.0) * (H - 0.5 * u.squaredNorm()), 1e-12);
  const double c = std::sqrt(c2);
  const double qn = u.dot(n);
  const double dp = pR - pL, dr = rR - rL;
  const Vec3 du = uR - uL;
  const double dqn = du.dot(n);
  // Wave speeds relative to the face, Harten's entropy fix on the acoustic waves.
  auto fix = [&](double l) {
    const double delta = 0.1 * c;
    const double a = std::abs(l);
    return a < delta ? 0.5 * (l * l + delta * delta) / delta : a;
  };
  const double l1 = fix(qn - vg - c), l2 = std::abs(qn - vg), l3 = fix(qn - vg + c);
  const double a1 = (dp - rho * c * dqn) / (2.0 * c2);
  const double a3 = (dp + rho * c * dqn) / (2.0 * c2);
  const double a2 = dr - dp / c2;
  const Vec3 dut = du - dqn * n;  // shear
  State D;
  D[0] = l1 * a1 + l2 * a2 + l3 * a3;
  D.segment<3>(1) = l1 * a1 * (u - c * n) + l2 * (a2 * u + rho * dut) + l3 * a3 * (u + c * n);
  D[4] = l1 * a1 * (H - c * qn) + l2 * (a2 * 0.5 * u.squaredNorm() + rho * u.dot(dut)) +
         l3 * a3 * (H + c * qn);
  return 0.5 * (FL + FR) - 0.5 * A * D;
}

}  // namespace

double limited_slope(double back, double fwd, Limiter limiter) {
  if (limiter == Limiter::none || back * fwd <= 0.0) return 0.0;
  if (limiter == Limiter::minmod) return back > 0.0 ? std::min(back, fwd) : std::max(back, fwd);
  return back * fwd * (back + fwd) / (back * back + fwd * fwd);  // van Albada
}

State roe_flux(const State& qL, const State& qR, const Vec3& S, double sg, double gamma) {
  return roe_from_primitive(primitive(qL, gamma), primitive(qR, gamma), S, sg, gamma);
}

UpwindResidual::UpwindResidual(const FlowField& layout, const SolverOptions& options, double gamma)
    : Residual(layout, options, gamma), w_(layout.data().size(), State::Zero()) {}

void UpwindResidual::evaluate(const Grid& grid_, const FlowField& f, const GridFluxes& gf,
                              const Vec3& omega, std::vector<State>& R) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double g = gamma_;
  const Limiter lim = options_.limiter;
  const std::vector<State>& q = f.data();

  // Face states of the MUSCL reconstruction between cells L and R (neighbours LL, RR);
  // the cell values where the reconstruction is not positive.
  auto face_flux = [&](long LL, long L, long Rr, long RR, const Vec3& S, double sg) -> State {
    State wl, wr;
    for (int v = 0; v < 5; ++v) {
      wl[v] = w_[L][v] + 0.5 * limited_slope(w_[L][v] - w_[LL][v], w_[Rr][v] - w_[L][v], lim);
      wr[v] = w_[Rr][v] - 0.5 * limited_slope(w_[Rr][v] - w_[L][v], w_[RR][v] - w_[Rr][v], lim);
    }
    if (!(wl[0] > 0.0 && wl[4] > 0.0)) wl = w_[L];
    if (!(wr[0] > 0.0 && wr[4] > 0.0)) wr = w_[Rr];
    return roe_from_primitive(wl, wr, S, sg, g);
  };

  // One parallel region for the whole residual (each loop work-shared).
#pragma omp parallel
  {
    cell_terms(grid_, f, gf, omega, false);
#pragma omp for schedule(static)
    for (long c = 0; c < static_cast<long>(q.size()); ++c)
      w_[c] = q[c][0] > 0.0 ? primitive(q[c], g) : State::Zero();
      // i faces: lines of constant (j, k).
#pragma omp for schedule(static)
    for (int j = 0; j < nj; ++j)
      for (int k = 0; k < nk; ++k) {
        for (int i = 0; i < ni; ++i) R[f.cell(i, j, k)].setZero();
        for (int fc = 0; fc < ni; ++fc) {
          const State F =
              face_flux(f.idx(fc - 2, j, k), f.idx(fc - 1, j, k), f.idx(fc, j, k),
                        f.idx(fc + 1, j, k), grid_.face_i(fc, j, k), gf.i(grid_, omega, fc, j, k));
          R[f.cell(grid_.wrap(fc - 1), j, k)] += F;
          R[f.cell(fc, j, k)] -= F;
        }
      }
      // j faces: lines of constant (i, k); the wall face carries pressure only.
#pragma omp for schedule(static)
    for (int i = 0; i < ni; ++i)
      for (int k = 0; k < nk; ++k) {
        if (options_.far_field_wall) {
          const State F =
              face_flux(f.idx(i, -2, k), f.idx(i, -1, k), f.idx(i, 0, k), f.idx(i, 1, k),
                        grid_.face_j(i, 0, k), gf.j(grid_, omega, i, 0, k));
          R[f.cell(i, 0, k)] -= F;
        } else {
          add_wall_face(grid_, f, gf, omega, i, k, R);
        }
        for (int fc = 1; fc <= nj; ++fc) {
          const State F =
              face_flux(f.idx(i, fc - 2, k), f.idx(i, fc - 1, k), f.idx(i, fc, k),
                        f.idx(i, fc + 1, k), grid_.face_j(i, fc, k), gf.j(grid_, omega, i, fc, k));
          R[f.cell(i, fc - 1, k)] += F;
          if (fc < nj) R[f.cell(i, fc, k)] -= F;
        }
      }
    add_conical_faces_and_source(grid_, f, gf, omega, R);
  }
}

}  // namespace wr
