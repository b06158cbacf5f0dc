#include "core/flow/residual.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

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

namespace {

// Martinelli's direction scaling at sigma = 0.5, without division:
//   lambda_i (1 + sqrt(lambda_j / lambda_i)) = lambda_i + sqrt(lambda_i lambda_j)  (one root);
//   3-D: lambda_i (1 + sqrt(lambda_j / lambda_i) + sqrt(lambda_k / lambda_i))
//        = lambda_i + sqrt(lambda_i) (sqrt(lambda_j) + sqrt(lambda_k))              (three roots).
inline void scaled_radii(double li, double lj, double& si, double& sj) {
  const double s = std::sqrt(li * lj);
  si = li + s;
  sj = lj + s;
}
inline void scaled_radii(double li, double lj, double lk, double& si, double& sj, double& sk) {
  const double a = std::sqrt(li), b = std::sqrt(lj), c = std::sqrt(lk);
  si = li + a * (b + c);
  sj = lj + b * (a + c);
  sk = lk + c * (a + b);
}

}  // namespace

template <bool ThreeD>
void Residual::cell_rows(const FlowField& f, const Vec3& omega) {
  const int ni = f.ni(), nj = f.nj(), nk = f.nk(), kp = f.kpad();
  const double g = gamma_, g1 = g - 1.0, wx = omega[0], wy = omega[1], wz = omega[2];
  // Rows (j, k) shared as one range, k outer: the rows in memory order (one after
  // another, not a plane apart), and in 3-D the threads split the layers as the
  // i and j faces' loops that read the rows do.
#pragma omp for schedule(static) collapse(2)
  for (int k = -kp; k < nk + kp; ++k)
    for (int j = -2; j < nj + 2; ++j) {
      const long c0 = f.idx(-2, j, k);
      const int n = ni + 4;
      const double* __restrict q = f[c0].data();  // cells' 5-vectors, contiguous
      const double* __restrict si = si_mean_[c0].data();
      const double* __restrict sj = sj_mean_[c0].data();
      const double* __restrict mi = mi_mean_[c0].data();
      const double* __restrict mj = mj_mean_[c0].data();
      const double* __restrict sk = ThreeD ? sk_mean_[c0].data() : nullptr;
      const double* __restrict mk = ThreeD ? mk_mean_[c0].data() : nullptr;
      const double *ni_ = &si_norm_[c0], *nj_ = &sj_norm_[c0];
      const double* nk_ = ThreeD ? &sk_norm_[c0] : nullptr;
      double *p = &p_[c0], *ux = &ux_[c0], *uy = &uy_[c0], *uz = &uz_[c0];
      double *q0 = &q0_[c0], *q1 = &q1_[c0], *q2 = &q2_[c0], *q3 = &q3_[c0], *q4 = &q4_[c0],
             *h = &h_[c0];
      double *lami = &lam_i_[c0], *lamj = &lam_j_[c0], *sci = &scaled_i_[c0], *scj = &scaled_j_[c0];
      double* lamk = ThreeD ? &lam_k_[c0] : nullptr;
      double* sck = ThreeD ? &scaled_k_[c0] : nullptr;
      // The state's planes first (a plain copy: GCC does not vectorise the 5-strided
      // loads together with the arithmetic), then the arithmetic on planes.
      for (int i = 0; i < n; ++i)
        q0[i] = q[5 * i], q1[i] = q[5 * i + 1], q2[i] = q[5 * i + 2], q3[i] = q[5 * i + 3],
        q4[i] = q[5 * i + 4];
      if (j < 0 || j >= nj || k < 0 || k >= nk) {
        // A ghost row: the faces' fluxes and sensors read its state; no face takes its
        // spectral radii (the faces at the boundaries take the inner cell's).
#pragma omp simd
        for (int i = 0; i < n; ++i) {
          const double r = q0[i], m1 = q1[i], m2 = q2[i], m3 = q3[i], e = q4[i];
          const double ir = 1.0 / r;
          const double pr = g1 * (e - 0.5 * (m1 * m1 + m2 * m2 + m3 * m3) / r);
          p[i] = pr, ux[i] = m1 * ir, uy[i] = m2 * ir, uz[i] = m3 * ir;
          h[i] = e + pr;
        }
        continue;
      }
#pragma omp simd
      for (int i = 0; i < n; ++i) {
        const double r = q0[i], m1 = q1[i], m2 = q2[i], m3 = q3[i], e = q4[i];
        const double ir = 1.0 / r;
        const double u = m1 * ir, v = m2 * ir, w = m3 * ir;
        // gas::pressure's arithmetic
        const double pr = g1 * (e - 0.5 * (m1 * m1 + m2 * m2 + m3 * m3) / r);
        p[i] = pr, ux[i] = u, uy[i] = v, uz[i] = w;
        h[i] = e + pr;
        const double cs = std::sqrt(g * pr * ir);
        const int t = 3 * i;
        const double sgi = wx * mi[t] + wy * mi[t + 1] + wz * mi[t + 2];
        const double sgj = wx * mj[t] + wy * mj[t + 1] + wz * mj[t + 2];
        const double li = std::abs(u * si[t] + v * si[t + 1] + w * si[t + 2] - sgi) + cs * ni_[i];
        const double lj = std::abs(u * sj[t] + v * sj[t + 1] + w * sj[t + 2] - sgj) + cs * nj_[i];
        lami[i] = li, lamj[i] = lj;
        if constexpr (ThreeD) {
          const double sgk = wx * mk[t] + wy * mk[t + 1] + wz * mk[t + 2];
          const double lk = std::abs(u * sk[t] + v * sk[t + 1] + w * sk[t + 2] - sgk) + cs * nk_[i];
          lamk[i] = lk;
          scaled_radii(li, lj, lk, sci[i], scj[i], sck[i]);
        } else {
          scaled_radii(li, lj, sci[i], scj[i]);
        }
      }
    }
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
  if (planes && scaled && sigma == 0.5 && !deforming) {
    // The central scheme's usual case, a row at a time in one vectorised loop.
    if (three_d)
      cell_rows<true>(f, omega);
    else
      cell_rows<false>(f, omega);
    return;
  }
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
              scaled_radii(li, lj, lk, scaled_i_[c], scaled_j_[c], scaled_k_[c]);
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
          if (sigma == 0.5) {
            scaled_radii(li, lj, scaled_i_[c], scaled_j_[c]);
          } else {
            scaled_i_[c] = li * (1.0 + std::pow(lj / li, sigma));
            scaled_j_[c] = lj * (1.0 + std::pow(li / lj, sigma));
          }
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
                                            std::vector<State>& R, double* const* planes) {
  const int ni = grid_.ni(), nj = grid_.nj();
  const double cg = gamma_;
  // k faces (conical similarity: both faces carry the cell's own state) and the
  // frame source  -rho omega x u  (moved to the residual side with + sign), from
  // the cell's velocity and pressure of cell_terms(); also the k faces' spectral
  // radius for the local time step.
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
  for (int j = 0; j < nj; ++j) {
    // A row of cells in one vectorised loop: the cells' 5-vectors (state, residual) by
    // stride, the rest from planes.
    const long c0 = f.idx(0, j, 0), e0 = f.cell(0, j, 0);
    const double* __restrict q = f[c0].data();
    double* __restrict r = R[e0].data();
    const double *ux = &ux_[c0], *uy = &uy_[c0], *uz = &uz_[c0], *pp = &p_[c0];
    const double *sx = &dkx_[e0], *sy = &dky_[e0], *sz = &dkz_[e0], *s2 = &dk2_[e0];
    const double *m0x = &mk0x_[e0], *m0y = &mk0y_[e0], *m0z = &mk0z_[e0];
    const double *m1x = &mk1x_[e0], *m1y = &mk1y_[e0], *m1z = &mk1z_[e0];
    const double* vol = &grid_.volume(0, j, 0);
    const double* gk0 = deform ? &gf.gk[e0] : nullptr;
    const double* gk1 = deform ? &gf.gk[e0 + layer] : nullptr;
    double* lk = &lam_k_[c0];
    // In chunks: the arithmetic vectorised into a chunk's buffers, then added to the
    // cells' 5-vectors (5-strided: a plain loop).
    constexpr int kChunk = 64;
    for (int i0 = 0; i0 < ni; i0 += kChunk) {
      const int m = std::min(kChunk, ni - i0);
      double ta[kChunk], t1[kChunk], t2[kChunk], t3[kChunk], t4[kChunk];
      double rq[kChunk], mxq[kChunk], myq[kChunk], mzq[kChunk], eq[kChunk];
      for (int t = 0; t < m; ++t) {
        const double* qi = q + 5 * (i0 + t);
        rq[t] = qi[0], mxq[t] = qi[1], myq[t] = qi[2], mzq[t] = qi[3], eq[t] = qi[4];
      }
      // Each case its own loop (a conditional load is control flow to the vectoriser).
      auto terms = [&](auto deform_tag) {
        constexpr bool kDeform = decltype(deform_tag)::value;
#pragma omp simd
        for (int t = 0; t < m; ++t) {
          const int i = i0 + t;
          const double g0 = wx * m0x[i] + wy * m0y[i] + wz * m0z[i] + (kDeform ? gk0[i] : 0.0);
          const double g1 = wx * m1x[i] + wy * m1y[i] + wz * m1z[i] + (kDeform ? gk1[i] : 0.0);
          const double dsg = g1 - g0;
          const double p = pp[i];
          const double Sx = sx[i], Sy = sy[i], Sz = sz[i];
          const double Un = ux[i] * Sx + uy[i] * Sy + uz[i] * Sz;
          const double v = vol[i];
          const double rho = rq[t], mx = mxq[t], my = myq[t], mz = mzq[t];
          // omega x (rho u)
          const double cx = wy * mz - wz * my, cy = wz * mx - wx * mz, cz = wx * my - wy * mx;
          ta[t] = Un - dsg;
          t1[t] = p * Sx + v * cx;
          t2[t] = p * Sy + v * cy;
          t3[t] = p * Sz + v * cz;
          t4[t] = p * Un;
          lk[i] = std::abs(Un - dsg) + std::sqrt(cg * p / rho * s2[i]);
        }
      };
      if (deform)
        terms(std::true_type{});
      else
        terms(std::false_type{});
      if (planes) {  // the central scheme's planes, before they are written to R
        double *p0 = planes[0] + e0 + i0, *p1 = planes[1] + e0 + i0, *p2 = planes[2] + e0 + i0,
               *p3 = planes[3] + e0 + i0, *p4 = planes[4] + e0 + i0;
#pragma omp simd
        for (int t = 0; t < m; ++t) {
          const double av = ta[t];
          p0[t] += av * rq[t];
          p1[t] = (p1[t] + av * mxq[t]) + t1[t];
          p2[t] = (p2[t] + av * myq[t]) + t2[t];
          p3[t] = (p3[t] + av * mzq[t]) + t3[t];
          p4[t] = (p4[t] + av * eq[t]) + t4[t];
        }
        continue;
      }
      for (int t = 0; t < m; ++t) {
        const int i = i0 + t;
        const double av = ta[t];
        double* ri = r + 5 * i;
        const double* qi = q + 5 * i;
        ri[0] += av * qi[0];
        ri[1] += av * qi[1];
        ri[2] += av * qi[2];
        ri[3] += av * qi[3];
        ri[4] += av * qi[4];
        ri[1] += t1[t];
        ri[2] += t2[t];
        ri[3] += t3[t];
        ri[4] += t4[t];
      }
    }
  }
}

}  // namespace wr
