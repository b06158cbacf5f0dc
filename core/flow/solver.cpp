#include "core/flow/solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/flow/parallel.hpp"

namespace wr {

double SteadyReport::drop() const {
  if (residual_first <= 0.0 || residual_last <= 0.0) return 0.0;
  return std::log10(residual_first / residual_last);
}

FlowSolver::FlowSolver(const Grid& grid, const FlowConditions& flow, const SolverOptions& options)
    : grid_(grid),
      flow_(flow),
      options_(options),
      field_(grid.ni(), grid.nj(), grid.nk()),
      residual_(Residual::make((options.validate(), field_), options, flow.gamma)),
      factorization_(Factorization::make(options, flow.gamma)) {
  flow_.validate();
  R_.assign(grid.cells(), State::Zero());
  dq_.assign(grid.cells(), State::Zero());
  dtau_.assign(grid.cells(), 0.0);
  diag_.assign(grid.cells(), 0.0);
  set_uniform(flow_.state(0.0));
}

void FlowSolver::symmetrize() {
  const int ni = grid_.ni();
  if (ni % 2 != 0) throw std::invalid_argument("symmetrize: an odd number of cells around");
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < ni; ++i) {
        const int m = grid_.mirror_i(i);
        if (m < i) continue;
        State& a = q(i, j, k);
        State& b = q(m, j, k);
        State mb = b;
        mb[2] = -mb[2];  // b's mirror image
        const State avg = 0.5 * (a + mb);
        a = avg;
        b = avg;
        b[2] = -b[2];
      }
}

void FlowSolver::set_flow(const FlowConditions& flow) {
  flow.validate();
  if (flow.gamma != flow_.gamma) throw std::invalid_argument("set_flow: gamma cannot change");
  flow_ = flow;
}

void FlowSolver::set_uniform(const State& qu) {
  std::fill(field_.data().begin(), field_.data().end(), qu);
  time_.have_history = false;
}

void FlowSolver::perturb_antisymmetric(double eps) {
  // A small side velocity of opposite sign on the two halves of the section
  // (odd in y): breaks the mirror symmetry without adding net sideslip.
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i) {
        const Vec3& c = grid_.centroid(i, j, k);
        State& qc = q(i, j, k);
        const double rho = qc[0];
        const Vec3 u = gas::velocity(qc);
        const double p = gas::pressure(qc, flow_.gamma);
        const double w = eps * flow_.mach * std::tanh(c.y() / (0.1 * std::max(c.x(), 0.05)));
        qc = gas::conservative(rho, u + Vec3(0.0, 0.0, w), p, flow_.gamma);
      }
}

State FlowSolver::mirror(const State& qc, const Vec3& S, double sg) const {
  const Vec3 u = gas::velocity(qc);
  const Vec3 ug = u - 2.0 * (u.dot(S) - sg) / S.squaredNorm() * S;
  return gas::conservative(qc[0], ug, gas::pressure(qc, flow_.gamma), flow_.gamma);
}

State FlowSolver::far_field_state(const State& qi, const Vec3& S, double sg, const State& qinf,
                                  double sinf) const {
  const double g = flow_.gamma;
  const double area = S.norm();
  const Vec3 n = S / area;
  const double vgn = sg / area;  // normal grid speed
  const Vec3 ui = gas::velocity(qi), uinf = gas::velocity(qinf);
  const double ci = gas::sound_speed(qi, g), cinf = gas::sound_speed(qinf, g);
  const double uni = ui.dot(n) - vgn, uninf = uinf.dot(n) - vgn;
  // Supersonic normal flow: everything from one side.
  if (uninf <= -cinf && uni <= -ci) return qinf;  // supersonic inflow
  if (uni >= ci && uninf >= cinf) return qi;      // supersonic outflow
  const double Rp = uni + 2.0 * ci / (g - 1.0);
  const double Rm = uninf - 2.0 * cinf / (g - 1.0);
  const double unb = 0.5 * (Rp + Rm);
  const double cb = 0.25 * (g - 1.0) * (Rp - Rm);
  const bool inflow = unb < 0.0;
  const State& ref = inflow ? qinf : qi;
  const double sref = inflow ? sinf : gas::entropy(qi, g);
  const double rhob = std::pow(cb * cb / (g * sref), 1.0 / (g - 1.0));
  const double pb = rhob * cb * cb / g;
  const Vec3 uref = gas::velocity(ref);
  const Vec3 ub = uref + (unb - (uref.dot(n) - vgn)) * n;
  return gas::conservative(rhob, ub, pb, g);
}

void FlowSolver::fill_ghosts(const RollState& s) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const Vec3 omega = s.omega();
  const State qinf = flow_.state(s.theta);
  // The free stream's entropy, which every inflow face takes: formed once a fill.
  const double sinf = gas::entropy(qinf, flow_.gamma);
  const bool three_d = field_.kpad() > 0;
  // One parallel region: the i, j and (3-D) k ghosts are different cells, each formed
  // from interior cells alone, so the three loops need no barrier between them.
#pragma omp parallel
  {
#pragma omp for schedule(static) collapse(2) nowait
    for (int k = 0; k < nk; ++k)
      for (int j = 0; j < nj; ++j) {
        q(-1, j, k) = q(ni - 1, j, k);
        q(-2, j, k) = q(ni - 2, j, k);
        q(ni, j, k) = q(0, j, k);
        q(ni + 1, j, k) = q(1, j, k);
      }
#pragma omp for schedule(static) collapse(2) nowait
    for (int k = 0; k < nk; ++k)
      for (int i = 0; i < ni; ++i) {
        const Vec3& Sw = grid_.face_j(i, 0, k);
        const double sgw = gfj(omega, i, 0, k);
        const Vec3& Sf = grid_.face_j(i, nj, k);
        const double sgf = gfj(omega, i, nj, k);
        if (grid_.inner(k) != InnerBoundary::wall) {
          // Across the axis or the wake's slit: the partner's cells.
          const int ip = grid_.partner(i, k);
          q(i, -1, k) = q(ip, 0, k);
          q(i, -2, k) = q(ip, 1, k);
        } else if (options_.far_field_wall) {
          q(i, -1, k) = far_field_state(q(i, 0, k), -Sw, -sgw, qinf, sinf);
          q(i, -2, k) = q(i, -1, k);
        } else {
          q(i, -1, k) = mirror(q(i, 0, k), Sw, sgw);
          q(i, -2, k) = mirror(q(i, 1, k), Sw, sgw);
        }
        q(i, nj, k) = far_field_state(q(i, nj - 1, k), Sf, sgf, qinf, sinf);
        q(i, nj + 1, k) = q(i, nj, k);
      }
    if (three_d) {
      // 3-D: the upstream face (the hemisphere's nose, no area; or an inflow plane) and
      // the exit plane, characteristic.
#pragma omp for schedule(static) nowait
      for (int j = 0; j < nj; ++j)
        for (int i = 0; i < ni; ++i) {
          const Vec3& S0 = grid_.face_k(i, j, 0);
          const Vec3& S1 = grid_.face_k(i, j, nk);
          q(i, j, -1) =
              S0.squaredNorm() > 0.0
                  ? far_field_state(q(i, j, 0), -S0, -gf_.k(grid_, omega, i, j, 0), qinf, sinf)
                  : qinf;
          q(i, j, -2) = q(i, j, -1);
          q(i, j, nk) =
              S1.squaredNorm() > 0.0
                  ? far_field_state(q(i, j, nk - 1), S1, gf_.k(grid_, omega, i, j, nk), qinf, sinf)
                  : q(i, j, nk - 1);
          q(i, j, nk + 1) = q(i, j, nk);
        }
    }
  }
}

void FlowSolver::residual(const RollState& s, std::vector<State>& R) {
  fill_ghosts(s);
  residual_->evaluate(grid_, field_, gf_, s.omega(), R);
}

// The pseudo-time right-hand side -(R + V S) into dq_ and V / dtau into diag_ at the
// current CFL (S a per-cell source, or none); the RMS density residual (R + V S) / V.
double FlowSolver::assemble_pseudo_time(const RollState& s, const std::vector<State>* source) {
  residual(s, R_);
  const int ni = grid_.ni(), nj = grid_.nj();
  const double sum = ordered_sum(nj * grid_.nk(), row_sums_, [&](int row) {
    const int j = row % nj, k = row / nj;
    // The row's local time steps in the same parallel loop (one fork-join less).
    local_time_steps_row(grid_, field_, *residual_, cfl_now_, j, k, dtau_);
    double part = 0.0;
    for (int i = 0; i < ni; ++i) {
      const long c = cell(i, j, k);
      const double V = grid_.volume(i, j, k);
      diag_[c] = V / dtau_[c];
      State rs = source ? State(R_[c] + V * (*source)[static_cast<size_t>(c)]) : R_[c];
      if (source && !dvdt_.empty()) rs += dvdt_[static_cast<size_t>(c)] * q(i, j, k);
      const double rr = rs[0] / V;
      part += rr * rr;
      dq_[c] = -rs;
    }
    return part;
  });
  return std::sqrt(sum / static_cast<double>(grid_.cells()));
}

double FlowSolver::steady_iteration(const RollState& s) {
  const double r = assemble_pseudo_time(s, nullptr);
  factorization_->solve(grid_, field_, gf_, s.omega(), diag_, dq_, &field_);
  return r;
}

double FlowSolver::harmonic_balance_residual(const RollState& s, const std::vector<State>& source,
                                             double cfl) {
  cfl_now_ = cfl;
  return assemble_pseudo_time(s, &source);
}

void FlowSolver::harmonic_balance_update(const RollState& s) {
  factorization_->solve(grid_, field_, gf_, s.omega(), diag_, dq_, &field_);
  ++steps_;
}

void FlowSolver::interior_state(std::vector<State>& out) const {
  out.resize(static_cast<size_t>(grid_.cells()));
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
#pragma omp parallel for schedule(static)
  for (int row = 0; row < nj * nk; ++row) {
    const int j = row % nj, k = row / nj;
    for (int i = 0; i < ni; ++i) out[static_cast<size_t>(cell(i, j, k))] = q(i, j, k);
  }
}

void FlowSolver::set_interior_state(const std::vector<State>& in) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
#pragma omp parallel for schedule(static)
  for (int row = 0; row < nj * nk; ++row) {
    const int j = row % nj, k = row / nj;
    for (int i = 0; i < ni; ++i) q(i, j, k) = in[static_cast<size_t>(cell(i, j, k))];
  }
}

void FlowSolver::interior_state(double* out) const {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
#pragma omp parallel for schedule(static)
  for (int row = 0; row < nj * nk; ++row) {
    const int j = row % nj, k = row / nj;
    for (int i = 0; i < ni; ++i) {
      const State& x = q(i, j, k);
      double* o = out + 5 * cell(i, j, k);
      for (int c = 0; c < 5; ++c) o[c] = x[c];
    }
  }
}

void FlowSolver::set_interior_state(const double* in) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
#pragma omp parallel for schedule(static)
  for (int row = 0; row < nj * nk; ++row) {
    const int j = row % nj, k = row / nj;
    for (int i = 0; i < ni; ++i) {
      State& x = q(i, j, k);
      const double* v = in + 5 * cell(i, j, k);
      for (int c = 0; c < 5; ++c) x[c] = v[c];
    }
  }
}

void FlowSolver::factored_solve(const RollState& s, std::vector<State>& rhs) {
  local_time_steps(grid_, field_, *residual_, cfl_now_, dtau_);
#pragma omp parallel for schedule(static) collapse(2)
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i)
        diag_[cell(i, j, k)] = grid_.volume(i, j, k) / dtau_[cell(i, j, k)];
  factorization_->solve(grid_, field_, gf_, s.omega(), diag_, rhs);
}

SteadyReport FlowSolver::solve_steady(const RollState& s,
                                      const std::function<void(int, double)>& progress) {
  SteadyReport rep;
  double cap = options_.effective_cfl();  // the CFL ramped to
  double ramp = options_.cfl_ramp;        // iterations of the ramp
  int ramp_start = 0;
  std::vector<State> good = field_.data();  // the last good state and its iteration
  int good_it = 0;
  const int max_backoffs = 6;
  for (int it = 0; it < options_.max_iters; ++it) {
    // Impulsive starts: ramp the CFL geometrically from 1 over the first iterations.
    const int k = it - ramp_start;
    cfl_now_ =
        ramp > 0 && k < ramp ? std::min(cap, std::pow(cap, static_cast<double>(k) / ramp)) : cap;
    const double r = steady_iteration(s);
    if (options_.impose_symmetry) symmetrize();
    std::string bad = non_physical_cell();
    if (bad.empty() && !std::isfinite(r)) bad = "a non-finite residual";
    if (bad.empty() && rep.residual_first > 0.0 && r > 100.0 * rep.residual_first) {
      std::ostringstream os;
      os << "the residual jumped to " << r << " (100 x the first)";
      bad = os.str();
    }
    if (!bad.empty()) {
      if (static_cast<int>(rep.backoffs.size()) == max_backoffs) {
        std::ostringstream os;
        os << "flow diverged at step " << it << ": " << bad << " (residual " << r << ") after "
           << max_backoffs << " back-offs of the CFL (to " << cap << ", ramp " << ramp << ")";
        throw DivergenceError(os.str(), it, r);
      }
      field_.data() = good;
      ramp = 2.0 * std::max(ramp, 25.0);
      if (rep.backoffs.size() >= 2) cap = std::max(1.0, 0.5 * cap);
      ramp_start = it + 1;
      rep.backoffs.push_back({it, good_it, cap, ramp, bad});
      continue;
    }
    if (it % 20 == 0) {
      good = field_.data();
      good_it = it;
    }
    if (rep.history.empty()) rep.residual_first = r;
    rep.residual_last = r;
    rep.history.push_back(r);
    rep.iterations = it + 1;
    if (progress) progress(it, r);
    if (r <= rep.residual_first * std::pow(10.0, -options_.residual_drop)) break;
  }
  rep.final_cfl = cap;
  return rep;
}

double FlowSolver::unsteady_step(double dt, const RollState& s_new) {
  return unsteady_step(dt, [&](int) { return s_new; });
}

void FlowSolver::set_instance_motion(std::vector<Vec3> points, const std::vector<Vec3>& velocity) {
  if (velocity.size() != points.size() || points.size() != grid_.points().size())
    throw std::invalid_argument("set_instance_motion: the points do not fit the grid");
  grid_.move_points(points);  // throws, leaving the grid, when a cell folds
  double vmax = 0.0;
  for (const Vec3& v : velocity) vmax = std::max(vmax, v.norm());
  gf_.moving = vmax > 0.0;
  if (!gf_.moving) {
    gf_.gi.clear();
    gf_.gj.clear();
    gf_.gk.clear();
    dvdt_.clear();
    return;
  }
  // A face's swept volume between X - e v and X + e v is a cubic in e with no constant
  // term (the hexahedron volume is cubic in its corners), so the fourth-order central
  // difference of the sweeps is its rate exactly: (8 S(e/2) - S(e)) / (6 e), S(e) the
  // sweep from -e to +e.  e moves the fastest point by 1e-3.
  const double e = 1e-3 / vmax;
  auto sweep = [&](double h, SweptVolumes& out) {
    std::vector<Vec3> a = points, b = points;
    for (size_t p = 0; p < a.size(); ++p) {
      a[p] -= h * velocity[p];
      b[p] += h * velocity[p];
    }
    swept_volumes(grid_, a, b, out);
  };
  SweptVolumes full, half;
  sweep(e, full);
  sweep(0.5 * e, half);
  auto rate = [&](const std::vector<double>& f, const std::vector<double>& h,
                  std::vector<double>& g) {
    g.resize(f.size());
    for (size_t n = 0; n < f.size(); ++n) g[n] = (8.0 * h[n] - f[n]) / (6.0 * e);
  };
  rate(full.i, half.i, gf_.gi);
  rate(full.j, half.j, gf_.gj);
  rate(full.k, half.k, gf_.gk);
  // dV/dt per cell: the faces' rates, outward (the sweeps' identity with the volumes).
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  dvdt_.assign(static_cast<size_t>(grid_.cells()), 0.0);
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        // The i and k faces share the cells' layout (the i faces wrap around).
        const size_t f =
            static_cast<size_t>(i + static_cast<long>(ni) * (j + static_cast<long>(nj) * k));
        const size_t fi1 = f - static_cast<size_t>(i) + static_cast<size_t>((i + 1) % ni);
        const size_t fj = static_cast<size_t>(i + static_cast<long>(ni) * (j + (nj + 1L) * k));
        dvdt_[static_cast<size_t>(cell(i, j, k))] =
            gf_.gi[fi1] - gf_.gi[f] + gf_.gj[fj + static_cast<size_t>(ni)] - gf_.gj[fj] +
            gf_.gk[f + static_cast<size_t>(ni) * nj] - gf_.gk[f];
      }
}

void FlowSolver::begin_grid_motion() {
  time_.begin_grid_motion(grid_);
  gf_.moving = true;
}

void FlowSolver::move_grid(std::vector<Vec3> points) {
  if (!time_.moving()) throw std::logic_error("move_grid before begin_grid_motion");
  prev_points_ = grid_.points();
  grid_.move_points(std::move(points));
  swept_volumes(grid_, prev_points_, grid_.points(), time_.pending_sweep());
}

void FlowSolver::restore(const Snapshot& s) {
  const size_t n = static_cast<size_t>(grid_.cells());
  if (s.q.size() != field_.data().size() ||
      (s.have_history && (s.qn.size() != n || s.qnm1.size() != n)))
    throw std::invalid_argument("snapshot does not fit the grid");
  field_.data() = s.q;
  time_.qn = s.qn;
  time_.qnm1 = s.qnm1;
  time_.have_history = s.have_history;
  steps_ = s.steps;
  time_.set_moving(s.moving);
  gf_.moving = s.moving;
  if (s.moving) {
    time_.vol_pending = s.vol_pending;
    time_.vol_n = s.vol_n;
    time_.vol_nm1 = s.vol_nm1;
    time_.sweep_prev = SweptVolumes{s.sweep_i, s.sweep_j, s.sweep_k};
    time_.clear_pending();
  }
}

double FlowSolver::unsteady_step(double dt, const std::function<RollState(int)>& frame) {
  cfl_now_ = options_.effective_cfl();
  time_.begin_step(grid_, field_, dt, gf_);
  double r_first = 0.0, r_last = 0.0;
  for (int m = 0; m < options_.subiterations; ++m) {
    const RollState s_new = frame(m);
    residual(s_new, R_);
    const double r =
        time_.assemble(grid_, field_, *residual_, R_, cfl_now_, dtau_, dt, diag_, dq_, row_sums_);
    if (m == 0) r_first = r;
    r_last = r;
    factorization_->solve(grid_, field_, gf_, s_new.omega(), diag_, dq_, &field_);
  }
  ++steps_;
  time_.end_step(grid_, gf_);
  check_physical(steps_, r_last);
  return r_first > 0.0 ? r_last / r_first : 0.0;
}

std::string FlowSolver::non_physical_cell() const {
  const double g = flow_.gamma;
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  // Any cell, rows shared between the threads; then the first in (k, j, i) order.
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad)
  for (int row = 0; row < nj * nk; ++row) {
    const int j = row % nj, k = row / nj;
    for (int i = 0; i < ni; ++i) {
      const State& qc = q(i, j, k);
      const double p = gas::pressure(qc, g);
      bad |= !(qc.allFinite() && qc[0] > 0.0 && p > 0.0) ? 1 : 0;
    }
  }
  if (!bad) return "";
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i) {
        const State& qc = q(i, j, k);
        const double p = gas::pressure(qc, g);
        if (!(qc.allFinite() && qc[0] > 0.0 && p > 0.0)) {
          std::ostringstream os;
          os << "cell (" << i << ", " << j << ", " << k << ") has rho = " << qc[0] << ", p = " << p;
          return os.str();
        }
      }
  return "";
}

void FlowSolver::check_physical(long step, double residual) const {
  const std::string bad = non_physical_cell();
  if (bad.empty()) return;
  std::ostringstream os;
  os << "flow diverged at step " << step << ": " << bad << " (residual " << residual << ")";
  throw DivergenceError(os.str(), step, residual);
}

Loads FlowSolver::loads(const RollState& s, const ReferenceValues& ref) const {
  (void)s;
  Loads L;
  const double pinf = flow_.p_inf();
  for (int k = 0; k < grid_.nk(); ++k) {
    if (grid_.inner(k) != InnerBoundary::wall) continue;
    for (int i = 0; i < grid_.ni(); ++i) {
      const double pw = wall_pressure(i, k);
      // The j = 0 face normal points away from the body, into the fluid.
      const Vec3 F = -(pw - pinf) * grid_.face_j(i, 0, k);
      L.force += F;
      L.moment += grid_.face_centre_j(i, 0, k).cross(F);
    }
  }
  if (grid_.is_conical()) {
    // Conical similarity: sectional force ~ x, sectional moment ~ x^2; the layer
    // [1, 1 + d] holds ((1+d)^2 - 1)/2 and ((1+d)^3 - 1)/3 of the per-unit values,
    // the whole wing (apex to x = 1) holds 1/2 and 1/3.
    const double d = grid_.axial_step();
    L.force /= (std::pow(1.0 + d, 2) - 1.0);
    L.moment /= (std::pow(1.0 + d, 3) - 1.0);
  }
  const double q = flow_.q_inf();
  L.CN = L.force.z() / (q * ref.area);
  L.CY = L.force.y() / (q * ref.area);
  L.Cr = L.moment.x() / (q * ref.area * ref.length);
  return L;
}

std::vector<WallPoint> FlowSolver::surface_cp(int k) const {
  std::vector<WallPoint> out;
  const double pinf = flow_.p_inf(), q = flow_.q_inf();
  for (int i = 0; i < grid_.ni(); ++i) {
    const Vec3 c = grid_.face_centre_j(i, 0, k);
    out.push_back({c.y() / c.x(), c.z() / c.x(), (wall_pressure(i, k) - pinf) / q});
  }
  return out;
}

}  // namespace wr
