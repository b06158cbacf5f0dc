// The discrete flow field and the grid fluxes of its faces: the data that the
// parts of the method (residual, factorisation, time levels, boundaries) share.
//
// FlowField: the conserved state of every cell with two ghost layers in i and j
// (i wraps around the body, j = -1, -2 mirror the wall, j = nj, nj + 1 hold the
// far field) and, on 3-D grids (nk > 1), in k (k = -1, -2 upstream, nk, nk + 1
// the exit); `cell()` numbers the interior cells for the per-cell arrays.
// GridFluxes: the grid flux of a face, sg = int v_grid . n dS, for the rigid
// rotation of the frame (omega . face moment) plus, on a deforming grid, the
// deformation's share (from swept volumes, so that the GCL holds).
#pragma once

#include <vector>

#include "core/grid/grid.hpp"

namespace wr {

class FlowField {
 public:
  FlowField() = default;
  FlowField(int ni, int nj, int nk)
      : ni_(ni),
        nj_(nj),
        nk_(nk),
        NI_(ni + 4),
        NJ_(nj + 4),
        kpad_(nk > 1 ? 2 : 0),
        q_(static_cast<size_t>(NI_) * NJ_ * (nk + 2 * kpad_), State::Zero()) {}

  int ni() const { return ni_; }
  int nj() const { return nj_; }
  int nk() const { return nk_; }
  long cells() const { return static_cast<long>(ni_) * nj_ * nk_; }
  /// Ghost layers in k: 2 on 3-D grids, 0 on the conical layer.
  int kpad() const { return kpad_; }
  /// Padded index of cell (i, j, k), i in [-2, ni + 2), j in [-2, nj + 2), k in [-kpad, nk + kpad).
  long idx(int i, int j, int k) const {
    return (i + 2) + NI_ * ((j + 2) + NJ_ * static_cast<long>(k + kpad_));
  }
  /// Interior index of cell (i, j, k).
  long cell(int i, int j, int k) const { return i + ni_ * (j + static_cast<long>(nj_) * k); }
  State& q(int i, int j, int k) { return q_[idx(i, j, k)]; }
  const State& q(int i, int j, int k) const { return q_[idx(i, j, k)]; }
  State& operator[](long padded) { return q_[padded]; }
  const State& operator[](long padded) const { return q_[padded]; }
  std::vector<State>& data() { return q_; }
  const std::vector<State>& data() const { return q_; }

 private:
  int ni_ = 0, nj_ = 0, nk_ = 0, NI_ = 0, NJ_ = 0, kpad_ = 0;
  std::vector<State> q_;
};

struct GridFluxes {
  bool moving = false;
  std::vector<double> gi, gj, gk;  // deformation fluxes per face (empty: none this step)

  double i(const Grid& g, const Vec3& w, int i, int j, int k) const {
    return w.dot(g.moment_i(i, j, k)) +
           (moving && !gi.empty() ? gi[g.wrap(i) + g.ni() * (j + static_cast<long>(g.nj()) * k)]
                                  : 0.0);
  }
  double j(const Grid& g, const Vec3& w, int i, int j, int k) const {
    return w.dot(g.moment_j(i, j, k)) +
           (moving && !gj.empty() ? gj[g.wrap(i) + g.ni() * (j + (g.nj() + 1L) * k)] : 0.0);
  }
  double k(const Grid& g, const Vec3& w, int i, int j, int k) const {
    return w.dot(g.moment_k(i, j, k)) +
           (moving && !gk.empty() ? gk[g.wrap(i) + g.ni() * (j + static_cast<long>(g.nj()) * k)]
                                  : 0.0);
  }
};

/// The grid fluxes of n faces from planes of their moments M, as GridFluxes gives them:
/// omega . M plus the deformation's share (`deform`, per face, when `moving` and not
/// empty).  A work-shared loop (omp for): called inside a parallel region, its faces are
/// shared among the threads.  With `wait` false the threads go on without a barrier
/// (the caller's next barrier must come before sg is read).
inline void grid_flux_planes(const Vec3& omega, const double* mx, const double* my,
                             const double* mz, const std::vector<double>& deform, bool moving,
                             long n, double* sg, bool wait = true) {
  const double wx = omega[0], wy = omega[1], wz = omega[2];
  const bool def = moving && !deform.empty();
  // A roll alone (omega along x, the workbench's motions) reads only the x moments: the
  // same sums, the zero terms left out.
  const bool roll = wy == 0.0 && wz == 0.0;
  auto face = [&](long c) {
    sg[c] = roll ? wx * mx[c] + (def ? deform[c] : 0.0)
                 : wx * mx[c] + wy * my[c] + wz * mz[c] + (def ? deform[c] : 0.0);
  };
  if (wait) {
#pragma omp for schedule(static)
    for (long c = 0; c < n; ++c) face(c);
  } else {
#pragma omp for schedule(static) nowait
    for (long c = 0; c < n; ++c) face(c);
  }
}

}  // namespace wr
