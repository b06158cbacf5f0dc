#include "core/grid/nd_smoother.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wr {

NavierDisplacementSmoother::NavierDisplacementSmoother(const Grid& base, double mach, const DeformationOptions& o)
    : base_(base), ni_(base.ni()), nj_(base.nj() + 1), kappa_(mach / o.mesh_reynolds), opt_(o) {
  o.validate();
  if (!base.is_conical()) throw std::invalid_argument("NavierDisplacementSmoother: conical grids only");
  const long np = static_cast<long>(ni_) * nj_;
  y0_.resize(np);
  z0_.resize(np);
  for (int j = 0; j < nj_; ++j)
    for (int i = 0; i < ni_; ++i) {
      const Vec3& p = base.point(i, j, 0);
      y0_[pid(i, j)] = p.y() / p.x();
      z0_[pid(i, j)] = p.z() / p.x();
    }
  // Chain-rule factors of the undeformed grid (central in i, one-sided at the j ends):
  // d/dy = (f_xi z_eta - f_eta z_xi) / J, d/dz = (-f_xi y_eta + f_eta y_xi) / J.
  m_yy_.assign(np, 0.0);
  m_ye_.assign(np, 0.0);
  m_zy_.assign(np, 0.0);
  m_ze_.assign(np, 0.0);
  for (int j = 0; j < nj_; ++j)
    for (int i = 0; i < ni_; ++i) {
      const int jm = std::max(j - 1, 0), jp = std::min(j + 1, nj_ - 1);
      const double yxi = 0.5 * (y0_[pid(i + 1, j)] - y0_[pid(i - 1, j)]);
      const double zxi = 0.5 * (z0_[pid(i + 1, j)] - z0_[pid(i - 1, j)]);
      const double yeta = (y0_[pid(i, jp)] - y0_[pid(i, jm)]) / (jp - jm);
      const double zeta = (z0_[pid(i, jp)] - z0_[pid(i, jm)]) / (jp - jm);
      const double J = yxi * zeta - yeta * zxi;
      const long p = pid(i, j);
      m_yy_[p] = zeta / J;
      m_ye_[p] = -zxi / J;
      m_zy_[p] = -yeta / J;
      m_ze_[p] = yxi / J;
    }
  auto dist = [&](long a, long b) { return std::hypot(y0_[a] - y0_[b], z0_[a] - z0_[b]); };
  ci_m_.assign(np, 0.0);
  ci_p_.assign(np, 0.0);
  cj_m_.assign(np, 0.0);
  cj_p_.assign(np, 0.0);
  for (int j = 1; j + 1 < nj_; ++j)
    for (int i = 0; i < ni_; ++i) {
      const long c = pid(i, j);
      const double hm = dist(c, pid(i - 1, j)), hp = dist(c, pid(i + 1, j));
      const double km = dist(c, pid(i, j - 1)), kp = dist(c, pid(i, j + 1));
      ci_m_[c] = 2.0 / (hm * (hm + hp));
      ci_p_[c] = 2.0 / (hp * (hm + hp));
      cj_m_[c] = 2.0 / (km * (km + kp));
      cj_p_[c] = 2.0 / (kp * (km + kp));
    }
  uy_.assign(np, 0.0);
  uz_.assign(np, 0.0);
}

// L u = lap u + grad(div u) / 3 at interior points (zero elsewhere).
void NavierDisplacementSmoother::operator_apply(const std::vector<double>& y, const std::vector<double>& z,
                                  std::vector<double>& ly, std::vector<double>& lz) const {
  const long np = static_cast<long>(ni_) * nj_;
  ly.assign(np, 0.0);
  lz.assign(np, 0.0);
  gdy_.assign(np, 0.0);
  gdz_.assign(np, 0.0);
  std::vector<double> div(np, 0.0);
  // Chain-rule derivatives on the undeformed grid (central in i, one-sided at the j ends).
  auto deriv = [&](const std::vector<double>& f, int i, int j, double& fy, double& fz) {
    const int jm = std::max(j - 1, 0), jp = std::min(j + 1, nj_ - 1);
    const long p = pid(i, j);
    const double fxi = 0.5 * (f[pid(i + 1, j)] - f[pid(i - 1, j)]);
    const double feta = (f[pid(i, jp)] - f[pid(i, jm)]) / (jp - jm);
    fy = fxi * m_yy_[p] + feta * m_ye_[p];
    fz = fxi * m_zy_[p] + feta * m_ze_[p];
  };
#pragma omp parallel for schedule(static)
  for (int j = 0; j < nj_; ++j)
    for (int i = 0; i < ni_; ++i) {
      double a, b, c, d;
      deriv(y, i, j, a, b);
      deriv(z, i, j, c, d);
      div[pid(i, j)] = a + d;
    }
  const int jlast = nj_ - 1;
#pragma omp parallel for schedule(static)
  for (int j = 1; j < jlast; ++j)
    for (int i = 0; i < ni_; ++i) {
      const long p = pid(i, j);
      auto lap = [&](const std::vector<double>& f) {
        return ci_m_[p] * (f[pid(i - 1, j)] - f[p]) + ci_p_[p] * (f[pid(i + 1, j)] - f[p]) +
               cj_m_[p] * (f[pid(i, j - 1)] - f[p]) + cj_p_[p] * (f[pid(i, j + 1)] - f[p]);
      };
      double gy, gz;
      deriv(div, i, j, gy, gz);
      gdy_[p] = gy / 3.0;
      gdz_[p] = gz / 3.0;
      ly[p] = lap(y) + grad_div_ * gdy_[p];
      lz[p] = lap(z) + grad_div_ * gdz_[p];
    }
}

void NavierDisplacementSmoother::factor(double a) {
  // (I - a lap) on the interior points, identity on the wall and far-field rows.
  const long np = static_cast<long>(ni_) * nj_;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<size_t>(np) * 5);
  for (int j = 0; j < nj_; ++j)
    for (int i = 0; i < ni_; ++i) {
      const long p = pid(i, j);
      if (j == 0 || j == nj_ - 1) {
        t.emplace_back(p, p, 1.0);
        continue;
      }
      t.emplace_back(p, p, 1.0 + a * (ci_m_[p] + ci_p_[p] + cj_m_[p] + cj_p_[p]));
      t.emplace_back(p, pid(i - 1, j), -a * ci_m_[p]);
      t.emplace_back(p, pid(i + 1, j), -a * ci_p_[p]);
      t.emplace_back(p, pid(i, j - 1), -a * cj_m_[p]);
      t.emplace_back(p, pid(i, j + 1), -a * cj_p_[p]);
    }
  Eigen::SparseMatrix<double> M(np, np);
  M.setFromTriplets(t.begin(), t.end());
  lu_.analyzePattern(M);
  lu_.factorize(M);
  if (lu_.info() != Eigen::Success) throw std::runtime_error("ND operator factorisation failed");
  factored_a_ = a;
}

DeformationReport NavierDisplacementSmoother::advance(const std::vector<double>& wall_dy, const std::vector<double>& wall_dz,
                                                     double dt) {
  if (wall_dy.size() != static_cast<size_t>(ni_) || wall_dz.size() != static_cast<size_t>(ni_))
    throw std::invalid_argument("NavierDisplacementSmoother::advance: wall displacement size");
  DeformationReport rep;
  const std::vector<double> y_old = uy_, z_old = uz_;
  // Start from the linear extrapolation of the last two steps (fewer iterations).
  if (have_prev_) {
    for (size_t p = 0; p < uy_.size(); ++p) {
      uy_[p] = 2.0 * uy_[p] - uy_prev_[p];
      uz_[p] = 2.0 * uz_[p] - uz_prev_[p];
    }
  }
  uy_prev_ = y_old;
  uz_prev_ = z_old;
  have_prev_ = true;
  for (int i = 0; i < ni_; ++i) {
    uy_[pid(i, 0)] = wall_dy[static_cast<size_t>(i)];
    uz_[pid(i, 0)] = wall_dz[static_cast<size_t>(i)];
  }
  // The tolerance scales with the largest displacement in the field, not the wall's:
  // as the flap swings through zero the wall displacement vanishes while the
  // interior still carries the earlier one (a wall-relative tolerance then asks for
  // round-off and takes the iteration limit).
  double scale = 0.0;
  for (size_t p = 0; p < uy_.size(); ++p) scale = std::max(scale, std::hypot(uy_[p], uz_[p]));
  const double tol = opt_.tolerance * std::max(scale, 1e-12);
  const double a = kappa_ * dt;
  if (a != factored_a_) factor(a);
  const long np = static_cast<long>(ni_) * nj_;
  std::vector<double> ly, lz;
  Eigen::VectorXd by(np), bz(np);
  for (int m = 0; m <= opt_.max_iterations; ++m) {
    // Residual of backward Euler, u - u_old - a (lap u + grad div u / 3).
    operator_apply(uy_, uz_, ly, lz);
    double res = 0.0;
    for (int j = 1; j + 1 < nj_; ++j)
      for (int i = 0; i < ni_; ++i) {
        const long p = pid(i, j);
        const double sy = src_y_.empty() ? 0.0 : dt * src_y_[p], sz = src_z_.empty() ? 0.0 : dt * src_z_[p];
        res = std::max(res, std::max(std::abs(y_old[p] + a * ly[p] + sy - uy_[p]),
                                     std::abs(z_old[p] + a * lz[p] + sz - uz_[p])));
      }
    if (m == 0) rep.residual_first = res;
    rep.residual_last = res;
    rep.iterations = m;
    if (res <= tol || m == opt_.max_iterations) break;
    // Laplacian implicit (sparse LU of the constant operator), grad-div lagged.
    for (int j = 0; j < nj_; ++j)
      for (int i = 0; i < ni_; ++i) {
        const long p = pid(i, j);
        if (j == 0 || j == nj_ - 1) {
          by[p] = uy_[p];
          bz[p] = uz_[p];
        } else {
          by[p] = y_old[p] + a * grad_div_ * gdy_[p] + (src_y_.empty() ? 0.0 : dt * src_y_[p]);
          bz[p] = z_old[p] + a * grad_div_ * gdz_[p] + (src_z_.empty() ? 0.0 : dt * src_z_[p]);
        }
      }
    Eigen::VectorXd sy, sz;
#pragma omp parallel sections
    {
#pragma omp section
      sy = lu_.solve(by);
#pragma omp section
      sz = lu_.solve(bz);
    }
    for (long p = 0; p < np; ++p) {
      uy_[p] = sy[p];
      uz_[p] = sz[p];
    }
  }
  return rep;
}

void NavierDisplacementSmoother::set_pressure(const std::vector<double>& p) {
  const long np = static_cast<long>(ni_) * nj_;
  if (static_cast<long>(p.size()) != np) throw std::invalid_argument("NavierDisplacementSmoother::set_pressure: size");
  src_y_.assign(static_cast<size_t>(np), 0.0);
  src_z_.assign(static_cast<size_t>(np), 0.0);
  const double c = opt_.pressure_coefficient;
  for (int j = 1; j + 1 < nj_; ++j)
    for (int i = 0; i < ni_; ++i) {
      const long q = pid(i, j);
      const double pxi = 0.5 * (p[pid(i + 1, j)] - p[pid(i - 1, j)]);
      const double peta = 0.5 * (p[pid(i, j + 1)] - p[pid(i, j - 1)]);
      src_y_[q] = -c * (pxi * m_yy_[q] + peta * m_ye_[q]);
      src_z_[q] = -c * (pxi * m_zy_[q] + peta * m_ze_[q]);
    }
}

std::vector<Vec3> NavierDisplacementSmoother::points() const {
  std::vector<Vec3> pts = base_.points();
  for (int k = 0; k <= base_.nk(); ++k)
    for (int j = 0; j < nj_; ++j)
      for (int i = 0; i < ni_; ++i) {
        Vec3& p = pts[base_.point_index(i, j, k)];
        const double x = p.x();
        p.y() = x * (y0_[pid(i, j)] + uy_[pid(i, j)]);
        p.z() = x * (z0_[pid(i, j)] + uz_[pid(i, j)]);
      }
  return pts;
}

double NavierDisplacementSmoother::max_displacement(int j) const {
  double m = 0.0;
  for (int i = 0; i < ni_; ++i) m = std::max(m, std::hypot(uy_[pid(i, j)], uz_[pid(i, j)]));
  return m;
}

void NavierDisplacementSmoother::restore(const Snapshot& s) {
  if (s.uy.size() != uy_.size() || s.uz.size() != uz_.size()) throw std::invalid_argument("deformation state size");
  uy_ = s.uy;
  uz_ = s.uz;
  uy_prev_ = s.uy_prev;
  uz_prev_ = s.uz_prev;
  have_prev_ = s.have_prev;
}

}  // namespace wr
