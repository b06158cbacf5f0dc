#include "core/flow/diagonal_factorization.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include "core/flow/characteristics.hpp"
#include "core/flow/scalar_tridiagonal.hpp"

namespace wr {

namespace {
constexpr int W = DiagonalFactorization<double>::kLanes;
static_assert(DiagonalFactorization<float>::kLanes == W);
/// A double of the state, the residual or the geometry in the sweeps' arithmetic.
template <class Real>
constexpr Real narrow(double x) {
  return static_cast<Real>(x);
}
}  // namespace

template <class Real>
void DiagonalFactorization<Real>::Bundle::resize(int n) {
  const size_t m = static_cast<size_t>(n) * W, m1 = m + W;
  for (auto* arr : {&rho, &u,   &v,   &w,  &c,  &nx, &ny, &nz, &a,  &w0,  &w1, &w2, &w3,  &w4,
                    &cp0, &cp1, &cp2, &z0, &z1, &z2, &kx, &ky, &kz, &ksg, &ir, &ic, &kar, &kia})
    arr->resize(m);
  for (auto* arr : {&lm, &lam, &cs}) arr->resize(m1);
}

template <class Real>
template <bool Primitive>
void DiagonalFactorization<Real>::to_waves(Bundle& b, int p, const Geometry& gm) const {
  // On entry: rho..c hold the conservative state, w0..w4 the rhs; gm the lanes'
  // direction S, |S|, 1 / |S| and grid flux.  On exit: the frame (velocity, c, 1 / rho
  // and 1 / c in ir and ic, the unit normal in nx..nz), U, c|S|, waves, and the
  // spectral radius sigma in lm one position up (the faces' dissipation formed from it
  // in place).
  const Real g = static_cast<Real>(gamma_), g1 = g - Real(1);
  const int o = p * W;
  Real* __restrict irb = &b.ir[o], * __restrict icb = &b.ic[o];
  const Real* __restrict gx = gm.sx;
  const Real* __restrict gy = gm.sy;
  const Real* __restrict gz = gm.sz;
  const Real* __restrict garea = gm.area;
  const Real* __restrict gia = gm.ia;
  const Real* __restrict gsg = gm.sg;
  Real* __restrict rho = &b.rho[o], * __restrict u = &b.u[o], * __restrict v = &b.v[o], * __restrict w = &b.w[o], * __restrict c = &b.c[o], * __restrict nx = &b.nx[o], * __restrict ny = &b.ny[o], * __restrict nz = &b.nz[o], * __restrict lam = &b.lam[o], * __restrict cs = &b.cs[o], * __restrict sigma = &b.lm[o + W], * __restrict w0 = &b.w0[o], * __restrict w1 = &b.w1[o], * __restrict w2 = &b.w2[o], * __restrict w3 = &b.w3[o], * __restrict w4 = &b.w4[o];
#pragma omp simd
  for (int l = 0; l < W; ++l) {
    const Real r = rho[l], ir = Real(1) / r;
    const Real uu = u[l] * ir, vv = v[l] * ir, ww = w[l] * ir;
    const Real pr = g1 * (c[l] - Real(0.5) * r * (uu * uu + vv * vv + ww * ww));
    // 1 / c = c / c^2: the root and the division side by side, not one after the other.
    const Real c2 = g * pr * ir, cc = std::sqrt(c2), ic = cc * (Real(1) / c2);
    const Real Sx = gx[l], Sy = gy[l], Sz = gz[l];
    const Real area = garea[l], ia = gia[l];
    irb[l] = ir;
    icb[l] = ic;
    const Real ex = Sx * ia, ey = Sy * ia, ez = Sz * ia;
    const Real U = uu * Sx + vv * Sy + ww * Sz - gsg[l];
    u[l] = uu;
    v[l] = vv;
    w[l] = ww;
    c[l] = cc;
    nx[l] = ex;
    ny[l] = ey;
    nz[l] = ez;
    lam[l] = U;
    cs[l] = cc * area;
    sigma[l] = std::abs(U) + cc * area;
    if constexpr (Primitive)  // w0..w4 hold the last sweep's primitive increment
      characteristics::primitive_to_waves(r, ir, ic, ex, ey, ez, w0[l], w1[l], w2[l], w3[l], w4[l],
                                          w0[l], w1[l], w2[l], w3[l], w4[l]);
    else
      characteristics::to_waves(r, ir, uu, vv, ww, cc, ic, ex, ey, ez, g1, w0[l], w1[l], w2[l],
                                w3[l], w4[l], w0[l], w1[l], w2[l], w3[l], w4[l]);
  }
}

template <class Real>
void DiagonalFactorization<Real>::face_dissipation(Bundle& b, int n, bool periodic, Real eimp) {
  // On entry lm[p + 1] holds position p's spectral radius; face p (between positions
  // p - 1 and p) takes eimp times their mean, going up so that each sigma is read
  // before it is replaced.  The ends: periodic, face 0 = face n between n - 1 and 0;
  // else each end cell's own radius.
  Real* lm = b.lm.data();
  for (int l = 0; l < W; ++l)
    lm[l] = periodic ? eimp * Real(0.5) * (lm[n * W + l] + lm[W + l]) : eimp * lm[W + l];
  for (int p = 1; p < n; ++p)
#pragma omp simd
    for (int l = 0; l < W; ++l)
      lm[p * W + l] = eimp * Real(0.5) * (lm[p * W + l] + lm[(p + 1) * W + l]);
  for (int l = 0; l < W; ++l) lm[n * W + l] = periodic ? lm[l] : eimp * lm[n * W + l];
}

template <class Real>
void DiagonalFactorization<Real>::solve_bundle(Bundle& b, int n, bool periodic, int lanes, int mode,
                                               const long* lc, long step, bool run,
                                               std::vector<State>& rhs, FlowField* add_to,
                                               const long* lp, long pstep) const {
  const std::array<Real*, 5> waves = {b.w0.data(), b.w1.data(), b.w2.data(), b.w3.data(),
                                      b.w4.data()};
  const std::array<Real*, 3> cp = {b.cp0.data(), b.cp1.data(), b.cp2.data()},
                             z = {b.z0.data(), b.z1.data(), b.z2.data()};
  if (periodic)
    solve_wave_lines<true, W>(n, b.lam.data(), b.cs.data(), b.lm.data(), b.a.data(), waves, cp, z);
  else
    solve_wave_lines<false, W>(n, b.lam.data(), b.cs.data(), b.lm.data(), b.a.data(), waves, cp, z);

  const Real ig1 = static_cast<Real>(1.0 / (gamma_ - 1.0));
  for (int p = 0; p < n; ++p) {
    const int o = p * W;
    Real* __restrict w0 = &b.w0[o], * __restrict w1 = &b.w1[o], * __restrict w2 = &b.w2[o], * __restrict w3 = &b.w3[o], * __restrict w4 = &b.w4[o];
    const Real *rho = &b.rho[o], *u = &b.u[o], *v = &b.v[o], *w = &b.w[o], *c = &b.c[o],
               *nx = &b.nx[o], *ny = &b.ny[o], *nz = &b.nz[o], *ap = &b.a[o], *ir = &b.ir[o],
               *ic = &b.ic[o];
    // The conical layer's dS_k: a run's read in place, else gathered.
    const long c0 = lc[0] + p * step;
    const Real *kx = run ? &dk_.sx[c0] : &b.kx[o], *ky = run ? &dk_.sy[c0] : &b.ky[o],
               *kz = run ? &dk_.sz[c0] : &b.kz[o], *ksg = run ? &dk_.sg[c0] : &b.ksg[o],
               *kar = run ? &dk_.area[c0] : &b.kar[o], *kia = run ? &dk_.ia[c0] : &b.kia[o];
    // What a sweep hands on: a T w as a primitive increment (to the next sweep); the
    // conical layer's step on a T w, conservative; or (the 3-D k sweep, the last) T w
    // itself, conservative.  One lane loop each, no branch inside it (a branch kept GCC
    // from vectorising).
    auto back = [&](auto mode_tag) {
      constexpr int kMode = decltype(mode_tag)::value;
#pragma omp simd
      for (int l = 0; l < W; ++l) {
        Real d0, d1, d2, d3, d4;
        characteristics::waves_to_primitive(rho[l], ir[l], c[l], ic[l], nx[l], ny[l], nz[l], w0[l],
                                            w1[l], w2[l], w3[l], w4[l], d0, d1, d2, d3, d4);
        const Real al = ap[l];
        if constexpr (kMode == kConicalStep) {
          // (aI + dF/dQ(dS_k)) dQ = a r, diagonalised in the normal of dS_k.
          const Real area = kar[l], ia = kia[l];
          const Real ex = kx[l] * ia, ey = ky[l] * ia, ez = kz[l] * ia;
          const Real U = u[l] * kx[l] + v[l] * ky[l] + w[l] * kz[l] - ksg[l];
          const Real ck = c[l] * area;
          Real k0, k1, k2, k3, k4;
          characteristics::primitive_to_waves(rho[l], ir[l], ic[l], ex, ey, ez, al * d0, al * d1,
                                              al * d2, al * d3, al * d4, k0, k1, k2, k3, k4);
          const Real i0 = Real(1) / (al + U);
          characteristics::waves_to_primitive(rho[l], ir[l], c[l], ic[l], ex, ey, ez, k0 * i0,
                                              k1 * i0, k2 * i0, k3 / (al + U + ck),
                                              k4 / (al + U - ck), d0, d1, d2, d3, d4);
        }
        if constexpr (kMode == kPrimitiveOut) {
          w0[l] = al * d0;
          w1[l] = al * d1;
          w2[l] = al * d2;
          w3[l] = al * d3;
          w4[l] = al * d4;
        } else {
          characteristics::to_conservative(rho[l], u[l], v[l], w[l], ig1, d0, d1, d2, d3, d4, w0[l],
                                           w1[l], w2[l], w3[l], w4[l]);
        }
      }
    };
    if (mode == kConicalStep)
      back(std::integral_constant<int, kConicalStep>{});
    else if (mode == kLastOut)
      back(std::integral_constant<int, kLastOut>{});
    else
      back(std::integral_constant<int, kPrimitiveOut>{});
    if (add_to) {
      for (int l = 0; l < lanes; ++l) {
        State& q = (*add_to)[lp[l] + p * pstep];
        q[0] += w0[l];
        q[1] += w1[l];
        q[2] += w2[l];
        q[3] += w3[l];
        q[4] += w4[l];
      }
      continue;
    }
    for (int l = 0; l < lanes; ++l) {
      State& out = rhs[lc[l] + p * step];
      out[0] = w0[l];
      out[1] = w1[l];
      out[2] = w2[l];
      out[3] = w3[l];
      out[4] = w4[l];
    }
  }
}

template <class Real>
void DiagonalFactorization<Real>::cache_geometry(const Grid& grid) {
  const int ni = grid.ni(), nj = grid.nj(), nk = grid.nk();
  const bool conical = grid.is_conical();
  const size_t cells = static_cast<size_t>(grid.cells());
  // The i lines' S, |S| and 1 / |S| are kept in the layout of their bundles only (line
  // L's cell i at ((L / W) ni + i) W + L % W; a short last bundle repeats its last line),
  // so that the i sweep reads them in place; their grid fluxes there are formed per solve.
  const int lines = nj * nk, bundles = (lines + W - 1) / W;
  const size_t laid = static_cast<size_t>(bundles) * ni * W;
  auto size = [&](Direction& d, size_t per_cell, size_t faces) {
    for (auto* a : {&d.sx, &d.sy, &d.sz, &d.area, &d.ia}) a->assign(per_cell, 0.0);
    d.sg.assign(cells, 0.0);
    for (auto* a : {&d.mx, &d.my, &d.mz, &d.g}) a->assign(faces, 0.0);
  };
  auto moment = [](Direction& d, long f, const Vec3& m) {
    d.mx[f] = m[0], d.my[f] = m[1], d.mz[f] = m[2];
  };
  auto mean = [](Direction& d, size_t e, const Vec3& S) {
    const double area = std::sqrt(S[0] * S[0] + S[1] * S[1] + S[2] * S[2]);
    d.sx[e] = narrow<Real>(S[0]), d.sy[e] = narrow<Real>(S[1]), d.sz[e] = narrow<Real>(S[2]),
    d.area[e] = narrow<Real>(area), d.ia[e] = narrow<Real>(1.0 / area);
  };
  size(di_, 0, cells);
  size(ib_, laid, 0);
  ib_.sg.assign(laid, 0.0);
  size(dj_, cells, static_cast<size_t>(ni) * (nj + 1) * nk);
  size(dk_, cells, static_cast<size_t>(ni) * nj * (nk + 1));
  for (int k = 0; k <= nk; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const long c = i + ni * (j + static_cast<long>(nj) * k);
        if (j < nj) moment(dk_, c, grid.moment_k(i, j, k));
        if (k == nk) continue;
        moment(dj_, i + ni * (j + (nj + 1L) * k), grid.moment_j(i, j, k));
        if (j == nj) continue;
        moment(di_, c, grid.moment_i(i, j, k));
        const Vec3 Si = 0.5 * (grid.face_i(i, j, k) + grid.face_i(i + 1, j, k));
        const int L = j + nj * k, last = L + 1 < lines ? L % W : W - 1;
        for (int l = L % W; l <= last; ++l)
          mean(ib_, (static_cast<size_t>(L / W) * ni + i) * W + l, Si);
        mean(dj_, c, 0.5 * (grid.face_j(i, j, k) + grid.face_j(i, j + 1, k)));
        mean(dk_, c,
             conical ? Vec3(grid.face_k(i, j, k + 1) - grid.face_k(i, j, k))
                     : Vec3(0.5 * (grid.face_k(i, j, k) + grid.face_k(i, j, k + 1))));
      }
  geometry_revision_ = grid.revision();
}

template <class Real>
void DiagonalFactorization<Real>::solve(const Grid& grid, const FlowField& f, const GridFluxes& gf,
                                        const Vec3& omega, const std::vector<double>& a,
                                        std::vector<State>& rhs, FlowField* add_to) {
  const int ni = grid.ni(), nj = grid.nj(), nk = grid.nk();
  const Real eimp = static_cast<Real>(0.5 * options_.implicit_dissipation);
  const int nmax = std::max({ni, nj, nk});
  const size_t threads = static_cast<size_t>(omp_get_max_threads());
  if (bundles_.size() < threads || bundles_[0].rho.size() < static_cast<size_t>(nmax) * W) {
    bundles_.resize(std::max(threads, bundles_.size()));
    for (auto& b : bundles_) b.resize(nmax);
  }
  if (geometry_revision_ != grid.revision()) cache_geometry(grid);
  // The conical layer is one cell in k: its step is pointwise and fuses with the
  // j sweep.  3-D: a third sweep of k lines, the frame source left explicit (no
  // wave basis diagonalises a rotation of the momentum).
  const bool fused_k = f.kpad() == 0;
  // Gathers cell (i, j, k) into position p, lane l of a bundle: the state, the
  // direction's mean face S, |S|, 1 / |S| and grid flux, a, and the rhs.
  // A direction's S, |S|, 1 / |S| and grid flux of cell c into element e of a bundle.
  using Lanes = Bundle::Lanes;
  auto put = [](Lanes& x, Lanes& y, Lanes& z, Lanes& area, Lanes& ia, Lanes& sg, int e, long c,
                const Direction& d) {
    x[e] = d.sx[c], y[e] = d.sy[c], z[e] = d.sz[c];
    area[e] = d.area[c], ia[e] = d.ia[c], sg[e] = d.sg[c];
  };
  auto gather = [&](Bundle& b, int p, int l, long padded, long c, const Direction* d) {
    const int e = p * W + l;
    const State& q = f[padded];
    const State& r = rhs[c];
    b.rho[e] = narrow<Real>(q[0]);
    b.u[e] = narrow<Real>(q[1]);
    b.v[e] = narrow<Real>(q[2]);
    b.w[e] = narrow<Real>(q[3]);
    b.c[e] = narrow<Real>(q[4]);
    if (d) put(b.cp0, b.cp1, b.cp2, b.z0, b.z1, b.z2, e, c, *d);  // scratch until the solves
    b.a[e] = narrow<Real>(a[c]);
    b.w0[e] = narrow<Real>(r[0]);
    b.w1[e] = narrow<Real>(r[1]);
    b.w2[e] = narrow<Real>(r[2]);
    b.w3[e] = narrow<Real>(r[3]);
    b.w4[e] = narrow<Real>(r[4]);
  };
  // The W consecutive cells c0 .. c0 + W - 1 (padded p0 ..): a by a constant-size copy
  // (moves, no library call); the direction's data is read in place.
  auto copy = [](Real* to, const double* from) {
    if constexpr (std::is_same_v<Real, double>)
      std::memcpy(to, from, W * sizeof(double));
    else
      for (int l = 0; l < W; ++l) to[l] = narrow<Real>(from[l]);
  };
  auto gather_run = [&](Bundle& b, int p, long p0, long c0) {
    const int o = p * W;
    copy(&b.a[o], &a[c0]);
    for (int l = 0; l < W; ++l) {
      const State& q = f[p0 + l];
      const State& r = rhs[c0 + l];
      const int e = o + l;
      b.rho[e] = narrow<Real>(q[0]), b.u[e] = narrow<Real>(q[1]), b.v[e] = narrow<Real>(q[2]),
      b.w[e] = narrow<Real>(q[3]), b.c[e] = narrow<Real>(q[4]);
      b.w0[e] = narrow<Real>(r[0]), b.w1[e] = narrow<Real>(r[1]), b.w2[e] = narrow<Real>(r[2]),
      b.w3[e] = narrow<Real>(r[3]), b.w4[e] = narrow<Real>(r[4]);
    }
  };
  // The geometry to_waves reads: a generic gather's (in the bundle's scratch), or a run's
  // W consecutive cells of the direction's own arrays.
  auto gathered = [](Bundle& b, int p) {
    const int o = p * W;
    return Geometry{&b.cp0[o], &b.cp1[o], &b.cp2[o], &b.z0[o], &b.z1[o], &b.z2[o]};
  };
  auto of_cells = [](const Direction& d, long c0) {
    return Geometry{&d.sx[c0], &d.sy[c0], &d.sz[c0], &d.area[c0], &d.ia[c0], &d.sg[c0]};
  };
  // Padded and interior index steps in j and k.
  const long pj = f.idx(0, 1, 0) - f.idx(0, 0, 0),
             pk = nk > 1 ? f.idx(0, 0, 1) - f.idx(0, 0, 0) : 0;
  const long cj = ni, ck = static_cast<long>(ni) * nj;
  const int bundles_i = (nj * nk + W - 1) / W, bundles_j = (ni * nk + W - 1) / W,
            bundles_k = (ni * nj + W - 1) / W;
#pragma omp parallel
  {
    // The faces' grid fluxes, omega . moment plus the deformation's share (as
    // GridFluxes gives them), then the cells' means (conical k: the difference).
    // The three directions' loops without a barrier between them (one after the last).
    auto face_fluxes = [&](Direction& d, const std::vector<double>& deform, bool wait) {
      grid_flux_planes(omega, d.mx.data(), d.my.data(), d.mz.data(), deform, gf.moving,
                       static_cast<long>(d.g.size()), d.g.data(), wait);
    };
    face_fluxes(di_, gf.gi, false);
    face_fluxes(dj_, gf.gj, false);
    face_fluxes(dk_, gf.gk, true);
#pragma omp for schedule(static)
    for (int jk = 0; jk < nj * nk; ++jk) {
      const int j = jk % nj, k = jk / nj;
      const long c0 = static_cast<long>(ni) * jk, fj0 = ni * (j + (nj + 1L) * k);
      const double *gi = di_.g.data() + c0, *gj = dj_.g.data() + fj0, *gk = dk_.g.data() + c0;
      Real *si = di_.sg.data() + c0, *sj = dj_.sg.data() + c0, *sk = dk_.sg.data() + c0;
      const long up = static_cast<long>(ni) * nj;  // k face above
      for (int i = 0; i < ni; ++i) {
        si[i] = narrow<Real>(0.5 * (gi[i] + gi[i + 1 < ni ? i + 1 : 0]));
        sj[i] = narrow<Real>(0.5 * (gj[i] + gj[i + ni]));
        sk[i] = narrow<Real>(fused_k ? gk[i + up] - gk[i] : 0.5 * (gk[i] + gk[i + up]));
      }
      // The i lines' grid flux in their bundles' layout (the last line fills a short
      // last bundle's idle lanes).
      const int last_lane = jk + 1 < nj * nk ? jk % W : W - 1;
      for (int l = jk % W; l <= last_lane; ++l) {
        Real* ib = ib_.sg.data() + static_cast<size_t>(jk / W) * ni * W + l;
        for (int i = 0; i < ni; ++i) ib[i * W] = si[i];
      }
    }
    Bundle& b = bundles_[static_cast<size_t>(omp_get_thread_num())];
    // Sweep i: periodic lines of constant (j, k), W of them a bundle.
#pragma omp for schedule(static)
    for (int bi = 0; bi < bundles_i; ++bi) {
      const int first = bi * W, lanes = std::min(W, nj * nk - first);
      long lp[W], lc[W];  // the lines' first cells, padded and interior
      for (int l = 0; l < W; ++l) {
        const int line = first + std::min(l, lanes - 1), j = line % nj, k = line / nj;
        lp[l] = f.idx(0, j, k), lc[l] = f.cell(0, j, k);
      }
      for (int i = 0; i < ni; ++i) {
        for (int l = 0; l < W; ++l) gather(b, i, l, lp[l] + i, lc[l] + i, nullptr);
        const size_t e = (static_cast<size_t>(bi) * ni + i) * W;
        to_waves<false>(
            b, i,
            Geometry{&ib_.sx[e], &ib_.sy[e], &ib_.sz[e], &ib_.area[e], &ib_.ia[e], &ib_.sg[e]});
      }
      // Face dissipation in place: position p's sigma is at lm[p + 1], face p of
      // cells p - 1 and p (periodic: face 0 = face ni) takes their mean.
      face_dissipation(b, ni, true, eimp);
      solve_bundle(b, ni, true, lanes, kPrimitiveOut, lc, 1, false, rhs);
    }
    // Sweep j: lines of constant (i, k) from the wall to the far field.
#pragma omp for schedule(static)
    for (int bj = 0; bj < bundles_j; ++bj) {
      const int first = bj * W, lanes = std::min(W, ni * nk - first);
      long lp[W], lc[W];
      for (int l = 0; l < W; ++l) {
        const int line = first + std::min(l, lanes - 1), i = line % ni, k = line / ni;
        lp[l] = f.idx(i, 0, k), lc[l] = f.cell(i, 0, k);
      }
      const bool run = lanes == W && lc[W - 1] == lc[0] + W - 1;  // consecutive cells
      for (int j = 0; j < nj; ++j) {
        const int o = j * W;
        if (run) {  // the geometry read in place, here and in the conical step
          const long c0 = lc[0] + j * cj;
          gather_run(b, j, lp[0] + j * pj, c0);
          to_waves<true>(b, j, of_cells(dj_, c0));
        } else {
          for (int l = 0; l < W; ++l) {
            const long c = lc[l] + j * cj;
            gather(b, j, l, lp[l] + j * pj, c, &dj_);
            if (fused_k) put(b.kx, b.ky, b.kz, b.kar, b.kia, b.ksg, o + l, c, dk_);
          }
          to_waves<true>(b, j, gathered(b, j));
        }
      }
      // The wall cell: its own spectral radius on the diagonal in place of the
      // slip Jacobian (an explicit wall alone lets the iteration overshoot there).
      face_dissipation(b, nj, false, eimp);
      solve_bundle(b, nj, false, lanes, fused_k ? kConicalStep : kPrimitiveOut, lc, cj, run, rhs,
                   fused_k ? add_to : nullptr, lp, pj);
    }
    if (!fused_k) {
      // Sweep k (3-D): lines of constant (i, j) from the inflow to the exit; the end
      // cells take their own spectral radius, as the j lines' do.  The last sweep:
      // dQ itself, not a dQ.
#pragma omp for schedule(static)
      for (int bk = 0; bk < bundles_k; ++bk) {
        const int first = bk * W, lanes = std::min(W, ni * nj - first);
        long lp[W], lc[W];
        for (int l = 0; l < W; ++l) {
          const int line = first + std::min(l, lanes - 1), i = line % ni, j = line / ni;
          lp[l] = f.idx(i, j, 0), lc[l] = f.cell(i, j, 0);
        }
        // Within a k plane the lines of a bundle are consecutive cells, unless the
        // bundle crosses a row (padded cells are not consecutive there).
        const bool run = lanes == W && lp[W - 1] == lp[0] + W - 1;
        for (int k = 0; k < nk; ++k) {
          if (run) {
            gather_run(b, k, lp[0] + k * pk, lc[0] + k * ck);
            to_waves<true>(b, k, of_cells(dk_, lc[0] + k * ck));
          } else {
            for (int l = 0; l < W; ++l) gather(b, k, l, lp[l] + k * pk, lc[l] + k * ck, &dk_);
            to_waves<true>(b, k, gathered(b, k));
          }
        }
        face_dissipation(b, nk, false, eimp);
        solve_bundle(b, nk, false, lanes, kLastOut, lc, ck, run, rhs, add_to, lp, pk);
      }
    }
  }
}

template class DiagonalFactorization<double>;
template class DiagonalFactorization<float>;

}  // namespace wr
