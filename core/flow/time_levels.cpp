#include "core/flow/time_levels.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/flow/gas.hpp"
#include "core/flow/parallel.hpp"

namespace wr {

void local_time_steps(const Grid& grid_, const FlowField& f, const Residual& res, double cfl,
                      std::vector<double>& dtau) {
  const int nj = grid_.nj(), nk = grid_.nk();
#pragma omp parallel for schedule(static) collapse(2)
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j) local_time_steps_row(grid_, f, res, cfl, j, k, dtau);
}

void local_time_steps_row(const Grid& grid_, const FlowField& f, const Residual& res, double cfl,
                          int j, int k, std::vector<double>& dtau) {
  for (int i = 0; i < grid_.ni(); ++i) {
    const long c = f.idx(i, j, k);
    const double lam = res.lambda_i(c) + res.lambda_j(c) + res.lambda_k(c);
    dtau[f.cell(i, j, k)] = cfl * grid_.volume(i, j, k) / lam;
  }
}

void DualTime::begin_grid_motion(const Grid& grid_) {
  if (moving_) return;
  moving_ = true;
  const long n = grid_.cells();
  vol_pending.resize(n);
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i)
        vol_pending[i + grid_.ni() * (j + static_cast<long>(grid_.nj()) * k)] =
            grid_.volume(i, j, k);
  vol_n = vol_pending;
  vol_nm1 = vol_pending;
  sweep_prev = SweptVolumes{};
  sweep_now_ = SweptVolumes{};
}

void DualTime::begin_step(const Grid& grid_, const FlowField& f, double dt, GridFluxes& gf) {
  const long n = grid_.cells();
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  if (!have_history) {
    qn.resize(n);
    qnm1.resize(n);
  }
  // Shift time levels: level n becomes n - 1 (a swap), the field level n (rows of
  // consecutive cells).
  if (have_history) std::swap(qn, qnm1);
  const bool first = !have_history;
#pragma omp parallel for schedule(static)
  for (int row = 0; row < nj * nk; ++row) {
    const int j = row % nj, k = row / nj;
    for (int i = 0; i < ni; ++i) {
      const long c = f.cell(i, j, k);
      if (first) qnm1[c] = f.q(i, j, k);
      qn[c] = f.q(i, j, k);
    }
  }
  bdf2_ = have_history;
  gf.moving = moving_;
  if (moving_) {
    if (!have_history) {
      vol_n = vol_pending;
      vol_nm1 = vol_pending;
    } else {
      vol_nm1 = vol_n;
      vol_n = vol_pending;
    }
    const bool bdf2 = bdf2_;
    auto combine = [&](const std::vector<double>& now, const std::vector<double>& prev,
                       std::vector<double>& g) {
      g.resize(now.size());
      for (size_t fc = 0; fc < now.size(); ++fc)
        g[fc] = bdf2 ? (1.5 * now[fc] - 0.5 * (prev.empty() ? 0.0 : prev[fc])) / dt : now[fc] / dt;
    };
    combine(sweep_now_.i, sweep_prev.i, gf.gi);
    combine(sweep_now_.j, sweep_prev.j, gf.gj);
    combine(sweep_now_.k, sweep_prev.k, gf.gk);
  }
}

double DualTime::assemble(const Grid& grid_, const FlowField& f, const Residual& res,
                          const std::vector<State>& R, double cfl, std::vector<double>& dtau,
                          double dt, std::vector<double>& diag, std::vector<State>& dq,
                          std::vector<double>& row_sums) const {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double c0 = bdf2_ ? 1.5 : 1.0, c1 = bdf2_ ? -2.0 : -1.0, c2 = bdf2_ ? 0.5 : 0.0;
  const double sum = ordered_sum(nj * nk, row_sums, [&](int row) {
    const int j = row % nj, k = row / nj;
    local_time_steps_row(grid_, f, res, cfl, j, k, dtau);  // one parallel loop for both
    double sum_row = 0.0;
    for (int i = 0; i < ni; ++i) {
      const long c = f.cell(i, j, k);
      const double V = grid_.volume(i, j, k);
      const State rs = moving_
                           ? State(R[c] + (c0 * V * f.q(i, j, k) + c1 * vol_n[c] * qn[c] +
                                           c2 * vol_nm1[c] * qnm1[c]) /
                                              dt)
                           : State(R[c] + V * (c0 * f.q(i, j, k) + c1 * qn[c] + c2 * qnm1[c]) / dt);
      diag[c] = V / dtau[c] + c0 * V / dt;
      dq[c] = -rs;
      const double rr = rs[0] / V;
      sum_row += rr * rr;
    }
    return sum_row;
  });
  return std::sqrt(sum / static_cast<double>(grid_.cells()));
}

void DualTime::end_step(const Grid& grid_, GridFluxes& gf) {
  have_history = true;
  if (!moving_) return;
  // The grid has reached level n+1: its volumes become level n at the next step.
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i)
        vol_pending[i + grid_.ni() * (j + static_cast<long>(grid_.nj()) * k)] =
            grid_.volume(i, j, k);
  std::swap(sweep_prev, sweep_now_);
  sweep_now_.clear();
  std::fill(gf.gi.begin(), gf.gi.end(), 0.0);
  std::fill(gf.gj.begin(), gf.gj.end(), 0.0);
  std::fill(gf.gk.begin(), gf.gk.end(), 0.0);
}

}  // namespace wr
