#include "core/flow/residual.hpp"

#include <algorithm>
#include <cmath>

#include "core/flow/central_residual.hpp"
#include "core/flow/gas.hpp"
#include "core/flow/upwind_residual.hpp"

namespace wr {

double wall_pressure(const FlowField& f, int i, int k, double gamma) {
  return extrapolated_wall_pressure(gas::pressure(f.q(i, 0, k), gamma),
                                    gas::pressure(f.q(i, 1, k), gamma));
}

std::unique_ptr<Residual> Residual::make(const FlowField& layout, const SolverOptions& options,
                                         double gamma) {
  if (options.scheme == FluxScheme::upwind && layout.kpad() > 0)
    throw InputError("solver.scheme",
                     "the upwind scheme solves conical flows only; 3-D flows use \"central\"");
  if (options.scheme == FluxScheme::upwind)
    return std::make_unique<UpwindResidual>(layout, options, gamma);
  return std::make_unique<CentralResidual>(layout, options, gamma);
}

Residual::Residual(const FlowField& layout, const SolverOptions& options, double gamma)
    : options_(options), gamma_(gamma) {
  const size_t padded = layout.data().size();
  p_.assign(padded, 0.0);
  for (auto* v : {&ux_, &uy_, &uz_}) v->assign(padded, 0.0);
  for (auto* v : {&si_mean_, &sj_mean_, &mi_mean_, &mj_mean_}) v->assign(padded, Vec3::Zero());
  si_norm_.assign(padded, 0.0);
  sj_norm_.assign(padded, 0.0);
  if (layout.kpad() > 0) {
    for (auto* v : {&sk_mean_, &mk_mean_}) v->assign(padded, Vec3::Zero());
    sk_norm_.assign(padded, 0.0);
  }
  lam_i_.assign(padded, 0.0);
  lam_j_.assign(padded, 0.0);
  lam_k_.assign(padded, 0.0);
  scaled_i_.assign(padded, 0.0);
  scaled_j_.assign(padded, 0.0);
  if (layout.kpad() > 0) scaled_k_.assign(padded, 0.0);
}

void Residual::cell_terms(const Grid& grid_, const FlowField& f, const GridFluxes& gf,
                          const Vec3& omega, bool scaled) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const int kp = f.kpad();  // 3-D: the k ghosts too
  const bool three_d = kp > 0;
  const double g = gamma_;
  const double sigma = options_.martinelli_exponent;
  // The cells' mean face vectors and moments change only with the grid: rebuilt when
  // its metrics have (every thread reads `stale` before the loop's barrier, and the
  // revision is set after it, so all take the same branch).
  const bool stale = metrics_revision_ != grid_.revision();
  if (stale) {
#pragma omp for schedule(static)
    for (int j = -2; j < nj + 2; ++j)
      for (int k = -kp; k < nk + kp; ++k)
        for (int i = -2; i < ni + 2; ++i) {
          const long c = f.idx(i, j, k);
          const int jj = std::clamp(j, 0, nj - 1), ii = grid_.wrap(i),
                    kk = std::clamp(k, 0, nk - 1);
          si_mean_[c] = 0.5 * (grid_.face_i(ii, jj, kk) + grid_.face_i(ii + 1, jj, kk));
          sj_mean_[c] = 0.5 * (grid_.face_j(ii, jj, kk) + grid_.face_j(ii, jj + 1, kk));
          mi_mean_[c] = 0.5 * (grid_.moment_i(ii, jj, kk) + grid_.moment_i(ii + 1, jj, kk));
          mj_mean_[c] = 0.5 * (grid_.moment_j(ii, jj, kk) + grid_.moment_j(ii, jj + 1, kk));
          si_norm_[c] = si_mean_[c].norm();
          sj_norm_[c] = sj_mean_[c].norm();
          if (three_d) {
            sk_mean_[c] = 0.5 * (grid_.face_k(ii, jj, kk) + grid_.face_k(ii, jj, kk + 1));
            mk_mean_[c] = 0.5 * (grid_.moment_k(ii, jj, kk) + grid_.moment_k(ii, jj, kk + 1));
            sk_norm_[c] = sk_mean_[c].norm();
          }
        }
#pragma omp single
    metrics_revision_ = grid_.revision();
  }
  const Vec3 zero = Vec3::Zero();
  const bool deforming = gf.moving && !(gf.gi.empty() && gf.gj.empty());
  const bool planes = !q0_.empty();
#pragma omp for schedule(static)
  for (int j = -2; j < nj + 2; ++j)
    for (int k = -kp; k < nk + kp; ++k)
      for (int i = -2; i < ni + 2; ++i) {
        const State& qc = f.q(i, j, k);
        const long c = f.idx(i, j, k);
        const double ir = 1.0 / qc[0];
        const Vec3 u = qc.segment<3>(1) * ir;
        const double p = gas::pressure(qc, g);
        p_[c] = p;
        ux_[c] = u[0];
        uy_[c] = u[1];
        uz_[c] = u[2];
        if (planes) {
          q0_[c] = qc[0];
          q1_[c] = qc[1];
          q2_[c] = qc[2];
          q3_[c] = qc[3];
          q4_[c] = qc[4];
          h_[c] = qc[4] + p;
        }
        const Vec3 &Si = si_mean_[c], &Sj = sj_mean_[c];
        double sgi = omega.dot(mi_mean_[c]), sgj = omega.dot(mj_mean_[c]);
        if (deforming) {
          // The deformation's share of the faces' grid fluxes (gf with no rotation).
          const int jj = std::clamp(j, 0, nj - 1), ii = grid_.wrap(i),
                    kk = std::clamp(k, 0, nk - 1);
          sgi += 0.5 * (gf.i(grid_, zero, ii, jj, kk) + gf.i(grid_, zero, ii + 1, jj, kk));
          sgj += 0.5 * (gf.j(grid_, zero, ii, jj, kk) + gf.j(grid_, zero, ii, jj + 1, kk));
        }
        const double cs = std::sqrt(g * p * ir);
        const double li = std::abs(u.dot(Si) - sgi) + cs * si_norm_[c];
        const double lj = std::abs(u.dot(Sj) - sgj) + cs * sj_norm_[c];
        lam_i_[c] = li;
        lam_j_[c] = lj;
        if (three_d) {
          // 3-D: the k direction is a real one; Martinelli's scaling of all three.
          const Vec3& Sk = sk_mean_[c];
          const double lk = std::abs(u.dot(Sk) - omega.dot(mk_mean_[c])) + cs * sk_norm_[c];
          lam_k_[c] = lk;
          if (scaled) {
            if (sigma == 0.5) {
              // lambda_i (1 + sqrt(lambda_j / lambda_i) + sqrt(lambda_k / lambda_i))
              //   = lambda_i + sqrt(lambda_i) (sqrt(lambda_j) + sqrt(lambda_k)): three roots, no
              //   division.
              const double si = std::sqrt(li), sj = std::sqrt(lj), sk = std::sqrt(lk);
              scaled_i_[c] = li + si * (sj + sk);
              scaled_j_[c] = lj + sj * (si + sk);
              scaled_k_[c] = lk + sk * (si + sj);
            } else {
              auto ratio = [&](double x, double y) { return std::pow(x / y, sigma); };
              scaled_i_[c] = li * (1.0 + ratio(lj, li) + ratio(lk, li));
              scaled_j_[c] = lj * (1.0 + ratio(li, lj) + ratio(lk, lj));
              scaled_k_[c] = lk * (1.0 + ratio(li, lk) + ratio(lj, lk));
            }
          }
          continue;
        }
        if (scaled) {
          // Direction scaling (Martinelli): lambda_i (1 + (lambda_j / lambda_i)^sigma), once per
          // cell. sigma = 0.5 (the default) by sqrt: pow took a tenth of the iteration.
          const double ri = sigma == 0.5 ? std::sqrt(lj / li) : std::pow(lj / li, sigma);
          scaled_i_[c] = li * (1.0 + ri);
          scaled_j_[c] = lj * (1.0 + (sigma == 0.5 ? 1.0 / ri : std::pow(li / lj, sigma)));
        }
      }
}

void Residual::add_wall_face(const Grid& grid_, const FlowField& f, const GridFluxes& gf,
                             const Vec3& omega, int i, int k, std::vector<State>& R) const {
  const Vec3& Sw = grid_.face_j(i, 0, k);
  const double sgw = gf.j(grid_, omega, i, 0, k);
  const double pw = wall_pressure(f, i, k, gamma_);
  State Fw = State::Zero();
  Fw.segment<3>(1) = pw * Sw;
  Fw[4] = pw * sgw;
  R[f.cell(i, 0, k)] -= Fw;
}

void Residual::add_conical_faces_and_source(const Grid& grid_, const FlowField& f,
                                            const GridFluxes& gf, const Vec3& omega,
                                            std::vector<State>& R) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double cg = gamma_;
  // k faces (conical similarity: both faces carry the cell's own state) and the
  // frame source  -rho omega x u  (moved to the residual side with + sign), from
  // the cell's velocity and pressure of cell_terms(); also the k faces' spectral
  // radius for the local time step.
  if (f.kpad() > 0) {
    // 3-D: the k faces are the scheme's; only the frame source here.
#pragma omp for schedule(static)
    for (int j = 0; j < nj; ++j)
      for (int k = 0; k < nk; ++k)
        for (int i = 0; i < ni; ++i) {
          const State& qc = f.q(i, j, k);
          R[f.cell(i, j, k)].segment<3>(1) +=
              grid_.volume(i, j, k) * omega.cross(Vec3(qc.segment<3>(1)));
        }
    return;
  }
  const bool stale = conical_revision_ != grid_.revision();
  const long cells = grid_.cells();
  if (stale) {
#pragma omp single
    for (auto* v : {&dkx_, &dky_, &dkz_, &dk2_, &mk0x_, &mk0y_, &mk0z_, &mk1x_, &mk1y_, &mk1z_})
      v->resize(static_cast<size_t>(cells));
#pragma omp for schedule(static)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const long e = f.cell(i, j, 0);
        const Vec3 dS = grid_.face_k(i, j, 1) - grid_.face_k(i, j, 0);
        const Vec3 &m0 = grid_.moment_k(i, j, 0), &m1 = grid_.moment_k(i, j, 1);
        dkx_[e] = dS[0], dky_[e] = dS[1], dkz_[e] = dS[2], dk2_[e] = dS.squaredNorm();
        mk0x_[e] = m0[0], mk0y_[e] = m0[1], mk0z_[e] = m0[2];
        mk1x_[e] = m1[0], mk1y_[e] = m1[1], mk1z_[e] = m1[2];
      }
#pragma omp single
    conical_revision_ = grid_.revision();
  }
  // The grid fluxes of the k faces as GridFluxes::k gives them (omega . moment plus
  // the deformation's share).
  const bool deform = gf.moving && !gf.gk.empty();
  const double wx = omega[0], wy = omega[1], wz = omega[2];
  const long layer = static_cast<long>(ni) * nj;
#pragma omp for schedule(static)
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const long c = f.idx(i, j, 0), e = f.cell(i, j, 0);
      const State& qc = f[c];
      const double g0 = wx * mk0x_[e] + wy * mk0y_[e] + wz * mk0z_[e] + (deform ? gf.gk[e] : 0.0);
      const double g1 =
          wx * mk1x_[e] + wy * mk1y_[e] + wz * mk1z_[e] + (deform ? gf.gk[e + layer] : 0.0);
      const double dsg = g1 - g0;
      const double ux = ux_[c], uy = uy_[c], uz = uz_[c];
      const double p = p_[c];
      const double Sx = dkx_[e], Sy = dky_[e], Sz = dkz_[e];
      const double Un = ux * Sx + uy * Sy + uz * Sz;
      const double vol = grid_.volume(i, j, 0);
      // omega x (rho u)
      const double mx = qc[1], my = qc[2], mz = qc[3];
      const double cx = wy * mz - wz * my, cy = wz * mx - wx * mz, cz = wx * my - wy * mx;
      State& r = R[e];
      const double a = Un - dsg;
      r[0] += a * qc[0];
      r[1] += a * qc[1];
      r[2] += a * qc[2];
      r[3] += a * qc[3];
      r[4] += a * qc[4];
      r[1] += p * Sx + vol * cx;
      r[2] += p * Sy + vol * cy;
      r[3] += p * Sz + vol * cz;
      r[4] += p * Un;
      lam_k_[c] = std::abs(Un - dsg) + std::sqrt(cg * p / qc[0] * dk2_[e]);
    }
}

}  // namespace wr
