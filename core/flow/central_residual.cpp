#include "core/flow/central_residual.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/flow/gas.hpp"
#include "core/flow/parallel.hpp"

namespace wr {

namespace {

inline double sensor(double pm, double p0, double pp) {
  return std::abs(pp - 2.0 * p0 + pm) / (pp + 2.0 * p0 + pm);
}

// The padded planes a face row reads.
struct StatePlanes {
  const double *q0, *q1, *q2, *q3, *q4, *h, *p, *u, *v, *w, *nu;
};

// The fluxes of n faces of a row: face f lies between cells L = r0 + f - s and
// R = r0 + f of the padded planes (s the stride of the faces' direction), its area
// vector, grid flux and dissipation coefficient at [f].  The face flux is
// 0.5 (F(qL) + F(qR)) from the cells' velocity and pressure, minus the blended
// 2nd/4th differences of the dissipated vector [rho, rho u, rho H].
inline void face_row(int n, long r0, long s, const StatePlanes& P, const double* __restrict sx,
                     const double* __restrict sy, const double* __restrict sz,
                     const double* __restrict sg, const double* __restrict lamf, double k2,
                     double k4, double* __restrict f0, double* __restrict f1, double* __restrict f2,
                     double* __restrict f3, double* __restrict f4) {
  const double* __restrict q0 = P.q0 + r0;
  const double* __restrict q1 = P.q1 + r0;
  const double* __restrict q2 = P.q2 + r0;
  const double* __restrict q3 = P.q3 + r0;
  const double* __restrict q4 = P.q4 + r0;
  const double* __restrict h = P.h + r0;
  const double* __restrict p = P.p + r0;
  const double* __restrict u = P.u + r0;
  const double* __restrict v = P.v + r0;
  const double* __restrict w = P.w + r0;
  const double* __restrict nu = P.nu + r0;
#pragma omp simd
  for (int f = 0; f < n; ++f) {
    const long R = f, L = f - s, LL = f - 2 * s, RR = f + s;
    const double Sx = sx[f], Sy = sy[f], Sz = sz[f], g = sg[f];
    const double UnL = u[L] * Sx + v[L] * Sy + w[L] * Sz, UnR = u[R] * Sx + v[R] * Sy + w[R] * Sz;
    const double aL = UnL - g, aR = UnR - g;
    const double pm = 0.5 * (p[L] + p[R]);
    const double eps2 = k2 * lamf[f] * std::max(nu[L], nu[R]);
    const double eps4 = std::max(0.0, k4 * lamf[f] - eps2);
    auto diss = [&](const double* __restrict x) {
      return eps2 * (x[R] - x[L]) - eps4 * (x[RR] - 3.0 * x[R] + 3.0 * x[L] - x[LL]);
    };
    f0[f] = 0.5 * (aL * q0[L] + aR * q0[R]) - diss(q0);
    f1[f] = (0.5 * (aL * q1[L] + aR * q1[R]) + pm * Sx) - diss(q1);
    f2[f] = (0.5 * (aL * q2[L] + aR * q2[R]) + pm * Sy) - diss(q2);
    f3[f] = (0.5 * (aL * q3[L] + aR * q3[R]) + pm * Sz) - diss(q3);
    f4[f] = (0.5 * (aL * q4[L] + aR * q4[R]) + 0.5 * (p[L] * UnL + p[R] * UnR)) - diss(h);
  }
}

}  // namespace

void CentralResidual::FacePlanes::resize(size_t n) {
  for (auto* a : {&sx, &sy, &sz, &mx, &my, &mz, &sg}) a->assign(n, 0.0);
}

CentralResidual::CentralResidual(const FlowField& layout, const SolverOptions& options,
                                 double gamma)
    : Residual(layout, options, gamma) {
  const size_t padded = layout.data().size();
  for (auto* a : {&q0_, &q1_, &q2_, &q3_, &q4_, &h_, &nu_i_, &nu_j_}) a->assign(padded, 0.0);
  if (layout.kpad() > 0) nu_k_.assign(padded, 0.0);
  for (auto& r : rs_) r.assign(static_cast<size_t>(layout.cells()), 0.0);
  if (layout.kpad() == 0)
    for (auto& g : fs_) g.assign(static_cast<size_t>(layout.ni()) * (layout.nj() + 1), 0.0);
}

void CentralResidual::cache_faces(const Grid& g) {
  const int ni = g.ni(), nj = g.nj(), nk = g.nk();
  auto fill = [](FacePlanes& fp, long at, const Vec3& S, const Vec3& M) {
    fp.sx[at] = S[0], fp.sy[at] = S[1], fp.sz[at] = S[2];
    fp.mx[at] = M[0], fp.my[at] = M[1], fp.mz[at] = M[2];
  };
  fi_.resize(static_cast<size_t>(ni) * nj * nk);
  fj_.resize(static_cast<size_t>(ni) * (nj + 1) * nk);
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i < ni; ++i) {
        if (j < nj)
          fill(fi_, i + ni * (j + static_cast<long>(nj) * k), g.face_i(i, j, k),
               g.moment_i(i, j, k));
        fill(fj_, i + ni * (j + (nj + 1L) * k), g.face_j(i, j, k), g.moment_j(i, j, k));
      }
  if (!g.is_conical()) {
    fk_.resize(static_cast<size_t>(ni) * nj * (nk + 1));
    for (int k = 0; k <= nk; ++k)
      for (int j = 0; j < nj; ++j)
        for (int i = 0; i < ni; ++i)
          fill(fk_, i + ni * (j + static_cast<long>(nj) * k), g.face_k(i, j, k),
               g.moment_k(i, j, k));
  }
  faces_revision_ = g.revision();
}

void CentralResidual::evaluate(const Grid& grid_, const FlowField& f, const GridFluxes& gf,
                               const Vec3& omega, std::vector<State>& R) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const bool three_d = f.kpad() > 0;
  const long sj = f.idx(0, 1, 0) - f.idx(0, 0, 0);                // padded stride in j
  const long sk = three_d ? f.idx(0, 0, 1) - f.idx(0, 0, 0) : 0;  // and in k
  auto idx = [&f](int i, int j, int k) { return f.idx(i, j, k); };
  auto cell = [&f](int i, int j, int k) { return f.cell(i, j, k); };
  if (faces_revision_ != grid_.revision()) cache_faces(grid_);

  const size_t threads = static_cast<size_t>(omp_get_max_threads());
  const size_t line = static_cast<size_t>(std::max({ni, nj, nk})) + 1;
  if (rows_.size() < threads || rows_[0].lamf.size() < line) {
    rows_.resize(std::max(threads, rows_.size()));
    for (auto& r : rows_)
      for (auto* a : {&r.lamf, &r.f0, &r.f1, &r.f2, &r.f3, &r.f4}) a->assign(line, 0.0);
  }
  const double k2 = options_.k2, k4 = options_.k4;
  // Without a barrier: the sensors' loop (which reads none of them) ends with the
  // barrier before the faces' loops read them.
  auto grid_fluxes = [&](FacePlanes& fp, const std::vector<double>& deform) {
    grid_flux_planes(omega, fp.mx.data(), fp.my.data(), fp.mz.data(), deform, gf.moving,
                     static_cast<long>(fp.sg.size()), fp.sg.data(), false);
  };
  const StatePlanes Pi{q0_.data(), q1_.data(), q2_.data(), q3_.data(), q4_.data(),  h_.data(),
                       p_.data(),  ux_.data(), uy_.data(), uz_.data(), nu_i_.data()};
  StatePlanes Pj = Pi, Pk = Pi;
  Pj.nu = nu_j_.data();
  Pk.nu = nu_k_.data();
  double *r0 = rs_[0].data(), *r1 = rs_[1].data(), *r2 = rs_[2].data(), *r3 = rs_[3].data(),
         *r4 = rs_[4].data();

  // One parallel region for the whole residual: the cell terms, the sensors and grid
  // fluxes, the i, j (and k) faces, the conical faces (each loop work-shared, a
  // barrier after each).
#pragma omp parallel
  {
    cell_terms(grid_, f, gf, omega, true);
    Row& row = rows_[static_cast<size_t>(omp_get_thread_num())];
    double *lamf = row.lamf.data(), *F0 = row.f0.data(), *F1 = row.f1.data(), *F2 = row.f2.data(),
           *F3 = row.f3.data(), *F4 = row.f4.data();
    grid_fluxes(fi_, gf.gi);
    grid_fluxes(fj_, gf.gj);
    if (three_d) grid_fluxes(fk_, gf.gk);
    // The sensors: in i on every line (the ghosts wrap); in j and k off in the first
    // and last cells (the stencil would reach the ghosts) and zero in the ghosts next
    // to them.
    const double* p = p_.data();
#pragma omp for schedule(static)
    for (int jk = 0; jk < (nj + 2) * nk; ++jk) {
      const int j = jk % (nj + 2) - 1, k = jk / (nj + 2);
      const long c0 = idx(0, j, k);
      if (j >= 0 && j < nj)
        for (long c = c0 - 1; c <= c0 + ni; ++c) nu_i_[c] = sensor(p[c - 1], p[c], p[c + 1]);
      const bool off = j <= 0 || j >= nj - 1;
      for (long c = c0; c < c0 + ni; ++c) nu_j_[c] = off ? 0.0 : sensor(p[c - sj], p[c], p[c + sj]);
    }
    if (three_d) {
#pragma omp for schedule(static)
      for (int jk = 0; jk < nj * (nk + 2); ++jk) {
        const int j = jk % nj, k = jk / nj - 1;
        const long c0 = idx(0, j, k);
        const bool off = k <= 0 || k >= nk - 1;
        for (long c = c0; c < c0 + ni; ++c)
          nu_k_[c] = off ? 0.0 : sensor(p[c - sk], p[c], p[c + sk]);
      }
    }

    // i faces: lines of constant (j, k); face fc between cells fc - 1 and fc, the
    // residual of cell i the flux of face i + 1 less that of face i (face ni = face 0).
    // On the conical layer without a barrier: the j faces' fluxes that follow read none
    // of the sums, and their loop ends with the barrier before the sums are added to.
    auto i_row = [&](int jk) {
      const int j = jk % nj, k = jk / nj;
      const long c0 = idx(0, j, k), at = static_cast<long>(ni) * jk, out = cell(0, j, k);
      const double* sc = scaled_i_.data() + c0;
      for (int fc = 0; fc < ni; ++fc) lamf[fc] = 0.5 * (sc[fc - 1] + sc[fc]);
      face_row(ni, c0, 1, Pi, fi_.sx.data() + at, fi_.sy.data() + at, fi_.sz.data() + at,
               fi_.sg.data() + at, lamf, k2, k4, F0, F1, F2, F3, F4);
      F0[ni] = F0[0], F1[ni] = F1[0], F2[ni] = F2[0], F3[ni] = F3[0], F4[ni] = F4[0];
#pragma omp simd
      for (int i = 0; i < ni; ++i) {
        r0[out + i] = F0[i + 1] - F0[i];
        r1[out + i] = F1[i + 1] - F1[i];
        r2[out + i] = F2[i + 1] - F2[i];
        r3[out + i] = F3[i + 1] - F3[i];
        r4[out + i] = F4[i + 1] - F4[i];
      }
    };
    // 3-D: each thread forms the faces of its own layers of cells, the i, j and k
    // faces one after another with no barrier between them (every cell's sums are
    // one thread's, in the same order); one barrier after the k faces.
    const Share layers = static_share(nk, omp_get_num_threads(), omp_get_thread_num());
    if (three_d) {
      for (int k = layers.begin; k < layers.end; ++k)
        for (int j = 0; j < nj; ++j) i_row(j + nj * k);
    } else {
#pragma omp for schedule(static) nowait
      for (int jk = 0; jk < nj * nk; ++jk) i_row(jk);
    }

    // j faces: rows of constant (j, k) from the wall (or pole or cut) to the far field.
    auto add_row = [&](long out, int n, double sign, const double* G0, const double* G1,
                       const double* G2, const double* G3, const double* G4) {
#pragma omp simd
      for (int i = 0; i < n; ++i) {
        r0[out + i] += sign * G0[i];
        r1[out + i] += sign * G1[i];
        r2[out + i] += sign * G2[i];
        r3[out + i] += sign * G3[i];
        r4[out + i] += sign * G4[i];
      }
    };
    // The fluxes of j faces (i0 .. i0 + n, fc, k) into G; false if the row has no
    // faces (a pole's).
    const double* sc = scaled_j_.data();
    auto j_row = [&](int k, int fc, int i0, int n, double* G0, double* G1, double* G2, double* G3,
                     double* G4) {
      const long c0 = idx(i0, fc, k), at = i0 + ni * (fc + (nj + 1L) * k);
      if (fc == 0) {
        const InnerBoundary inner = grid_.inner(k);
        if (inner == InnerBoundary::wall && !options_.far_field_wall) {
          // The slip wall's pressure flux (0, p_w S, p_w sg), p_w extrapolated from
          // the first two cells.
          for (int l = 0; l < n; ++l) {
            const double pw = extrapolated_wall_pressure(p[c0 + l], p[c0 + l + sj]);
            G0[l] = 0.0;
            G1[l] = pw * fj_.sx[at + l];
            G2[l] = pw * fj_.sy[at + l];
            G3[l] = pw * fj_.sz[at + l];
            G4[l] = pw * fj_.sg[at + l];
          }
          return true;
        }
        if (inner == InnerBoundary::pole) return false;  // a pole's face has no area
        // Verification mode: the wall face a far-field face like the outer one.  The
        // wake's slit: an interior face between the cell and its partner across it
        // (the ghosts hold the partner's cells), the same flux on both sides.
        for (int l = 0; l < n; ++l) {
          const int i = i0 + l;
          lamf[l] = inner == InnerBoundary::cut
                        ? 0.5 * (sc[c0 + l] + sc[idx(grid_.partner(i, k), 0, k)])
                        : sc[c0 + l];
        }
      } else if (fc < nj) {
        for (int l = 0; l < n; ++l) lamf[l] = 0.5 * (sc[c0 + l - sj] + sc[c0 + l]);
      } else {
        for (int l = 0; l < n; ++l) lamf[l] = sc[c0 + l - sj];
      }
      // Near the wall the 4th difference reaches the mirrored ghost; that is intended.
      face_row(n, c0, sj, Pj, fj_.sx.data() + at, fj_.sy.data() + at, fj_.sz.data() + at,
               fj_.sg.data() + at, lamf, k2, k4, G0, G1, G2, G3, G4);
      return true;
    };
    if (three_d) {
      // The thread's layers, the rows summed as they come.
      for (int k = layers.begin; k < layers.end; ++k)
        for (int fc = 0; fc <= nj; ++fc) {
          if (!j_row(k, fc, 0, ni, F0, F1, F2, F3, F4)) continue;
          if (fc > 0) add_row(cell(0, fc - 1, k), ni, 1.0, F0, F1, F2, F3, F4);
          if (fc < nj) add_row(cell(0, fc, k), ni, -1.0, F0, F1, F2, F3, F4);
        }
    } else {
      // The conical layer: the rows' fluxes first (shared by rows), then each row of
      // cells takes its lower face's flux and its upper one's, in that order (threads
      // that split a row of cells would share its cache lines).
      double *g0 = fs_[0].data(), *g1 = fs_[1].data(), *g2 = fs_[2].data(), *g3 = fs_[3].data(),
             *g4 = fs_[4].data();
#pragma omp for schedule(static)
      for (int fc = 0; fc <= nj; ++fc) {
        const long o = static_cast<long>(ni) * fc;
        if (!j_row(0, fc, 0, ni, g0 + o, g1 + o, g2 + o, g3 + o, g4 + o))
          for (long c = o; c < o + ni; ++c) g0[c] = g1[c] = g2[c] = g3[c] = g4[c] = 0.0;
      }
      // Without a barrier: the conical faces' loop next adds to the same rows, shared
      // out the same way (a static schedule over the same nj rows), so each thread
      // finds its own rows done.
#pragma omp for schedule(static) nowait
      for (int j = 0; j < nj; ++j) {
        const long o = static_cast<long>(ni) * j, out = cell(0, j, 0);
        add_row(out, ni, -1.0, g0 + o, g1 + o, g2 + o, g3 + o, g4 + o);
        add_row(out, ni, 1.0, g0 + o + ni, g1 + o + ni, g2 + o + ni, g3 + o + ni, g4 + o + ni);
      }
    }

    if (three_d) {
      // k faces: plane by plane from the inflow (k = 0) to the exit, rows in memory
      // order, each thread the faces of its own layers of cells (the face between two
      // threads' layers formed by both, each adding to its own cells: the same sums in
      // the same order).
      const double* sck = scaled_k_.data();
      const int k0 = layers.begin, k1 = layers.end;
      for (int fc = k0; fc <= k1; ++fc)
        for (int j = 0; j < nj; ++j) {
          const long c0 = idx(0, j, fc),
                     at = static_cast<long>(ni) * (j + static_cast<long>(nj) * fc);
          for (int i = 0; i < ni; ++i)
            lamf[i] = fc == 0    ? sck[c0 + i]
                      : fc == nk ? sck[c0 + i - sk]
                                 : 0.5 * (sck[c0 + i - sk] + sck[c0 + i]);
          face_row(ni, c0, sk, Pk, fk_.sx.data() + at, fk_.sy.data() + at, fk_.sz.data() + at,
                   fk_.sg.data() + at, lamf, k2, k4, F0, F1, F2, F3, F4);
          if (fc > k0) add_row(cell(0, j, fc - 1), ni, 1.0, F0, F1, F2, F3, F4);
          if (fc < k1) add_row(cell(0, j, fc), ni, -1.0, F0, F1, F2, F3, F4);
        }
      // The thread's cells are done (their faces' sums are its own): the frame source
      // V omega x (rho u) added as they go into the cell-ordered residual, with no
      // barrier (the region's end is the one before R is read).
      const double wx = omega[0], wy = omega[1], wz = omega[2];
      for (int k = k0; k < k1; ++k)
        for (int j = 0; j < nj; ++j) {
          const long e0 = cell(0, j, k);
          const double* __restrict q = f[idx(0, j, k)].data();
          const double* __restrict vol = &grid_.volume(0, j, k);
          double* __restrict r = R[static_cast<size_t>(e0)].data();
          for (int i = 0; i < ni; ++i) {
            const long e = e0 + i;
            const double mx = q[5 * i + 1], my = q[5 * i + 2], mz = q[5 * i + 3], v = vol[i];
            r[5 * i] = r0[e];
            r[5 * i + 1] = r1[e] + v * (wy * mz - wz * my);
            r[5 * i + 2] = r2[e] + v * (wz * mx - wx * mz);
            r[5 * i + 3] = r3[e] + v * (wx * my - wy * mx);
            r[5 * i + 4] = r4[e];
          }
        }
    } else {
      // The conical faces and frame source into the planes, then the cell-ordered
      // residual.
      double* const planes[5] = {r0, r1, r2, r3, r4};
      add_conical_faces_and_source(grid_, f, gf, omega, R, planes);
      const long cells = f.cells();
#pragma omp for schedule(static)
      for (long c = 0; c < cells; ++c) {
        State& r = R[c];
        r[0] = r0[c];
        r[1] = r1[c];
        r[2] = r2[c];
        r[3] = r3[c];
        r[4] = r4[c];
      }
    }
  }
}

}  // namespace wr
