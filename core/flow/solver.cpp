#include "core/flow/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace wr {

void SolverOptions::validate() const {
  if (max_iters < 1) throw InputError("solver.max_iters", "must be >= 1, got " + std::to_string(max_iters));
  if (!(cfl > 0.0 && cfl <= 1e4)) throw InputError("solver.cfl", "must lie in (0, 1e4], got " + std::to_string(cfl));
  if (!(k2 >= 0.0 && k2 <= 2.0)) throw InputError("solver.k2", "must lie in [0, 2], got " + std::to_string(k2));
  if (!(k4 >= 0.0 && k4 <= 0.2)) throw InputError("solver.k4", "must lie in [0, 0.2], got " + std::to_string(k4));
  if (subiterations < 1 || subiterations > 100)
    throw InputError("solver.subiterations", "must lie in [1, 100], got " + std::to_string(subiterations));
  if (!(residual_drop > 0.0 && residual_drop < 16.0))
    throw InputError("solver.residual_drop", "must lie in (0, 16), got " + std::to_string(residual_drop));
  if (!(implicit_dissipation >= 0.0 && implicit_dissipation <= 10.0))
    throw InputError("solver.implicit_dissipation", "must lie in [0, 10], got " + std::to_string(implicit_dissipation));
  if (!(martinelli_exponent >= 0.0 && martinelli_exponent <= 1.0))
    throw InputError("solver.martinelli_exponent", "must lie in [0, 1], got " + std::to_string(martinelli_exponent));
  if (cfl_ramp < 0 || cfl_ramp > 100000)
    throw InputError("solver.cfl_ramp", "must lie in [0, 100000] iterations, got " + std::to_string(cfl_ramp));
}

double SteadyReport::drop() const {
  if (residual_first <= 0.0 || residual_last <= 0.0) return 0.0;
  return std::log10(residual_first / residual_last);
}

FlowSolver::FlowSolver(const Grid& grid, const FlowConditions& flow, const SolverOptions& options)
    : grid_(grid), flow_(flow), options_(options), NI_(grid.ni() + 4), NJ_(grid.nj() + 4) {
  flow_.validate();
  options_.validate();
  if (!grid_.is_conical()) throw std::invalid_argument("FlowSolver: only conical grids so far");
  const long padded = static_cast<long>(NI_) * NJ_ * grid.nk();
  q_.assign(padded, State::Zero());
  p_.assign(padded, 0.0);
  lam_i_.assign(padded, 0.0);
  lam_j_.assign(padded, 0.0);
  R_.assign(grid.cells(), State::Zero());
  dq_.assign(grid.cells(), State::Zero());
  dtau_.assign(grid.cells(), 0.0);
  diag_.assign(grid.cells(), 0.0);
  set_uniform(flow_.state(0.0));
}

void FlowSolver::set_uniform(const State& qu) {
  std::fill(q_.begin(), q_.end(), qu);
  have_history_ = false;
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
        const double w = eps * flow_.mach * std::tanh(c.y() / (0.1 * c.x()));
        qc = gas::conservative(rho, u + Vec3(0.0, 0.0, w), p, flow_.gamma);
      }
}

State FlowSolver::mirror(const State& qc, const Vec3& S, double sg) const {
  const Vec3 u = gas::velocity(qc);
  const Vec3 ug = u - 2.0 * (u.dot(S) - sg) / S.squaredNorm() * S;
  return gas::conservative(qc[0], ug, gas::pressure(qc, flow_.gamma), flow_.gamma);
}

State FlowSolver::far_field_state(const State& qi, const Vec3& S, double sg, const State& qinf) const {
  const double g = flow_.gamma;
  const double area = S.norm();
  const Vec3 n = S / area;
  const double vgn = sg / area;  // normal grid speed
  const Vec3 ui = gas::velocity(qi), uinf = gas::velocity(qinf);
  const double ci = gas::sound_speed(qi, g), cinf = gas::sound_speed(qinf, g);
  const double uni = ui.dot(n) - vgn, uninf = uinf.dot(n) - vgn;
  // Supersonic normal flow: everything from one side.
  if (uninf <= -cinf && uni <= -ci) return qinf;  // supersonic inflow
  if (uni >= ci && uninf >= cinf) return qi;       // supersonic outflow
  const double Rp = uni + 2.0 * ci / (g - 1.0);
  const double Rm = uninf - 2.0 * cinf / (g - 1.0);
  const double unb = 0.5 * (Rp + Rm);
  const double cb = 0.25 * (g - 1.0) * (Rp - Rm);
  const bool inflow = unb < 0.0;
  const State& ref = inflow ? qinf : qi;
  const double sref = gas::pressure(ref, g) / std::pow(ref[0], g);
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
  for (int k = 0; k < nk; ++k) {
    for (int j = 0; j < nj; ++j) {
      q(-1, j, k) = q(ni - 1, j, k);
      q(-2, j, k) = q(ni - 2, j, k);
      q(ni, j, k) = q(0, j, k);
      q(ni + 1, j, k) = q(1, j, k);
    }
    for (int i = 0; i < ni; ++i) {
      const Vec3& Sw = grid_.face_j(i, 0, k);
      const double sgw = gfj(omega, i, 0, k);
      const Vec3& Sf = grid_.face_j(i, nj, k);
      const double sgf = gfj(omega, i, nj, k);
      if (options_.far_field_wall) {
        q(i, -1, k) = far_field_state(q(i, 0, k), -Sw, -sgw, qinf);
        q(i, -2, k) = q(i, -1, k);
      } else {
        q(i, -1, k) = mirror(q(i, 0, k), Sw, sgw);
        q(i, -2, k) = mirror(q(i, 1, k), Sw, sgw);
      }
      q(i, nj, k) = far_field_state(q(i, nj - 1, k), Sf, sgf, qinf);
      q(i, nj + 1, k) = q(i, nj, k);
    }
  }
}

double FlowSolver::wall_pressure(int i, int k) const {
  const double p0 = pressure(i, 0, k), p1 = pressure(i, 1, k);
  const double pw = 1.5 * p0 - 0.5 * p1;
  return pw > 0.0 ? pw : p0;
}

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

void FlowSolver::residual(const RollState& s, std::vector<State>& R) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double g = flow_.gamma;
  const Vec3 omega = s.omega();
  fill_ghosts(s);
  const double sigma = options_.martinelli_exponent;

  // Pressure and directional spectral radii, cell by cell (ghosts included).
#pragma omp parallel for schedule(static)
  for (int j = -2; j < nj + 2; ++j)
    for (int k = 0; k < nk; ++k)
      for (int i = -2; i < ni + 2; ++i) {
        const State& qc = q(i, j, k);
        const long c = idx(i, j, k);
        p_[c] = gas::pressure(qc, g);
        const int jj = std::clamp(j, 0, nj - 1);
        const int ii = grid_.wrap(i);
        const Vec3 Si = 0.5 * (grid_.face_i(ii, jj, k) + grid_.face_i(ii + 1, jj, k));
        const Vec3 Sj = 0.5 * (grid_.face_j(ii, jj, k) + grid_.face_j(ii, jj + 1, k));
        const double sgi = 0.5 * (gfi(omega, ii, jj, k) + gfi(omega, ii + 1, jj, k));
        const double sgj = 0.5 * (gfj(omega, ii, jj, k) + gfj(omega, ii, jj + 1, k));
        lam_i_[c] = gas::spectral_radius(qc, Si, sgi, g);
        lam_j_[c] = gas::spectral_radius(qc, Sj, sgj, g);
      }
  // Direction scaling (Martinelli): lambda_i (1 + (lambda_j / lambda_i)^sigma).
  auto scaled_i = [&](long c) { return lam_i_[c] * (1.0 + std::pow(lam_j_[c] / lam_i_[c], sigma)); };
  auto scaled_j = [&](long c) { return lam_j_[c] * (1.0 + std::pow(lam_i_[c] / lam_j_[c], sigma)); };

  auto face_flux = [&](const State& qLL, const State& qL, const State& qR, const State& qRR, double pLL,
                       double pL, double pR, double pRR, double lamf, const Vec3& S, double sg, double nuL,
                       double nuR) -> State {
    State f = 0.5 * (gas::flux(qL, S, sg, g) + gas::flux(qR, S, sg, g));
    const double eps2 = options_.k2 * lamf * std::max(nuL, nuR);
    const double eps4 = std::max(0.0, options_.k4 * lamf - eps2);
    const State wLL = diss_vector(qLL, pLL), wL = diss_vector(qL, pL), wR = diss_vector(qR, pR),
                wRR = diss_vector(qRR, pRR);
    f -= eps2 * (wR - wL) - eps4 * (wRR - 3.0 * wR + 3.0 * wL - wLL);
    return f;
  };

  // i faces: lines of constant (j, k).
#pragma omp parallel for schedule(static)
  for (int j = 0; j < nj; ++j)
    for (int k = 0; k < nk; ++k) {
      for (int i = 0; i < ni; ++i) R[cell(i, j, k)].setZero();
      for (int f = 0; f < ni; ++f) {
        const long LL = idx(f - 2, j, k), L = idx(f - 1, j, k), Rr = idx(f, j, k), RR = idx(f + 1, j, k);
        const double nuL = sensor(p_[LL], p_[L], p_[Rr]);
        const double nuR = sensor(p_[L], p_[Rr], p_[RR]);
        const double lamf = 0.5 * (scaled_i(L) + scaled_i(Rr));
        const Vec3& S = grid_.face_i(f, j, k);
        const double sg = gfi(omega, f, j, k);
        const State F = face_flux(q_[LL], q_[L], q_[Rr], q_[RR], p_[LL], p_[L], p_[Rr], p_[RR], lamf, S, sg,
                                  nuL, nuR);
        R[cell(grid_.wrap(f - 1), j, k)] += F;
        R[cell(f, j, k)] -= F;
      }
    }
  // j faces: lines of constant (i, k).
#pragma omp parallel for schedule(static)
  for (int i = 0; i < ni; ++i)
    for (int k = 0; k < nk; ++k) {
      const Vec3& Sw = grid_.face_j(i, 0, k);
      const double sgw = gfj(omega, i, 0, k);
      if (options_.far_field_wall) {
        // Verification mode: the wall face is a far-field face like the outer one.
        const long LL = idx(i, -2, k), L = idx(i, -1, k), Rr = idx(i, 0, k), RR = idx(i, 1, k);
        const double lamf = scaled_j(Rr);
        const State F = face_flux(q_[LL], q_[L], q_[Rr], q_[RR], p_[LL], p_[L], p_[Rr], p_[RR], lamf, Sw,
                                  sgw, 0.0, 0.0);
        R[cell(i, 0, k)] -= F;
      } else {
        const double pw = wall_pressure(i, k);
        State Fw = State::Zero();
        Fw.segment<3>(1) = pw * Sw;
        Fw[4] = pw * sgw;
        R[cell(i, 0, k)] -= Fw;
      }
      for (int f = 1; f <= nj; ++f) {
        const long LL = idx(i, f - 2, k), L = idx(i, f - 1, k), Rr = idx(i, f, k), RR = idx(i, f + 1, k);
        const double nuL = f - 1 >= 1 ? sensor(p_[LL], p_[L], p_[Rr]) : 0.0;
        const double nuR = f <= nj - 2 ? sensor(p_[L], p_[Rr], p_[RR]) : 0.0;
        const double lamf = f < nj ? 0.5 * (scaled_j(L) + scaled_j(Rr)) : scaled_j(L);
        const Vec3& S = grid_.face_j(i, f, k);
        const double sg = gfj(omega, i, f, k);
        // Near the wall the 4th difference reaches the mirrored ghost; that is intended.
        const State F = face_flux(q_[LL], q_[L], q_[Rr], q_[RR], p_[LL], p_[L], p_[Rr], p_[RR], lamf, S, sg,
                                  nuL, nuR);
        R[cell(i, f - 1, k)] += F;
        if (f < nj) R[cell(i, f, k)] -= F;
      }
    }
  // k faces (conical similarity: both faces carry the cell's own state) and the
  // frame source  -rho omega x u  (moved to the residual side with + sign).
#pragma omp parallel for schedule(static)
  for (int j = 0; j < nj; ++j)
    for (int k = 0; k < nk; ++k)
      for (int i = 0; i < ni; ++i) {
        const State& qc = q(i, j, k);
        const Vec3 dS = grid_.face_k(i, j, k + 1) - grid_.face_k(i, j, k);
        const double dsg = (gfk(omega, i, j, k + 1) - gfk(omega, i, j, k));
        State& r = R[cell(i, j, k)];
        r += gas::flux(qc, dS, dsg, g);
        r.segment<3>(1) += grid_.volume(i, j, k) * omega.cross(Vec3(qc.segment<3>(1)));
      }
}

void FlowSolver::local_time_steps(const RollState& s, std::vector<double>& dtau) {
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double g = flow_.gamma;
  const Vec3 omega = s.omega();
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const long c = idx(i, j, k);
        const Vec3 dS = grid_.face_k(i, j, k + 1) - grid_.face_k(i, j, k);
        const double dsg = (gfk(omega, i, j, k + 1) - gfk(omega, i, j, k));
        const double lam = lam_i_[c] + lam_j_[c] + gas::spectral_radius(q_[c], dS, dsg, g);
        dtau[cell(i, j, k)] = cfl_now_ * grid_.volume(i, j, k) / lam;
      }
}

void FlowSolver::implicit_solve(const RollState& s, const std::vector<double>& a, std::vector<State>& rhs) {
  // (aI + L_i) a^-1 (aI + L_j) a^-1 (aI + L_k) dQ = rhs,  in three sweeps.
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  const double g = flow_.gamma;
  const Vec3 omega = s.omega();
  const double eimp = 0.5 * options_.implicit_dissipation;

  auto lam_face = [&](const State& qL, const State& qR, const Vec3& S, double sg) {
    return 0.5 * (gas::spectral_radius(qL, S, sg, g) + gas::spectral_radius(qR, S, sg, g));
  };

  const int nmax = std::max(ni, nj);
  const size_t threads = static_cast<size_t>(omp_get_max_threads());
  if (line_buffers_.size() < threads || line_buffers_[0].lo.size() < static_cast<size_t>(nmax)) {
    line_buffers_.resize(std::max(threads, line_buffers_.size()));
    for (auto& b : line_buffers_) {
      b.lo.resize(nmax);
      b.di.resize(nmax);
      b.up.resize(nmax);
      b.r.resize(nmax);
      b.periodic.reserve(nmax);
    }
  }
  // Sweep i: periodic lines.
#pragma omp parallel
  {
    LineBuffers& buf = line_buffers_[static_cast<size_t>(omp_get_thread_num())];
    std::vector<Block>&lo = buf.lo, &di = buf.di, &up = buf.up;
    std::vector<State>& r = buf.r;
    BlockLineScratch& scratch = buf.periodic;
#pragma omp for schedule(static)
    for (int j = 0; j < nj; ++j)
      for (int k = 0; k < nk; ++k) {
        for (int i = 0; i < ni; ++i) {
          const State& qc = q(i, j, k);
          const State& qm = q(i - 1, j, k);
          const State& qp = q(i + 1, j, k);
          const Vec3& Sm = grid_.face_i(i, j, k);
          const Vec3& Sp = grid_.face_i(i + 1, j, k);
          const double sgm = gfi(omega, i, j, k);
          const double sgp = gfi(omega, i + 1, j, k);
          const double lm = eimp * lam_face(qm, qc, Sm, sgm), lp = eimp * lam_face(qc, qp, Sp, sgp);
          di[i] = 0.5 * gas::flux_jacobian(qc, Sp - Sm, sgp - sgm, g);
          di[i].diagonal().array() += a[cell(i, j, k)] + lm + lp;
          lo[i] = -0.5 * gas::flux_jacobian(qm, Sm, sgm, g);
          lo[i].diagonal().array() -= lm;
          up[i] = 0.5 * gas::flux_jacobian(qp, Sp, sgp, g);
          up[i].diagonal().array() -= lp;
          r[i] = rhs[cell(i, j, k)];
        }
        solve_periodic_block_tridiagonal(ni, lo.data(), di.data(), up.data(), r.data(), scratch);
        for (int i = 0; i < ni; ++i) rhs[cell(i, j, k)] = a[cell(i, j, k)] * r[i];
      }
    // Sweep j: wall to far field.
#pragma omp for schedule(static)
    for (int i = 0; i < ni; ++i)
      for (int k = 0; k < nk; ++k) {
        for (int j = 0; j < nj; ++j) {
          const State& qc = q(i, j, k);
          const Vec3& Sm = grid_.face_j(i, j, k);
          const Vec3& Sp = grid_.face_j(i, j + 1, k);
          const double sgm = gfj(omega, i, j, k);
          const double sgp = gfj(omega, i, j + 1, k);
          const State& qp = q(i, j + 1, k);
          const double lp = eimp * lam_face(qc, qp, Sp, sgp);
          di[j] = 0.5 * gas::flux_jacobian(qc, Sp, sgp, g);
          di[j].diagonal().array() += a[cell(i, j, k)] + lp;
          if (j == 0 && !options_.far_field_wall) {
            di[j] -= gas::wall_flux_jacobian(qc, Sm, sgm, g);
          } else {
            const State& qm = q(i, j - 1, k);
            const double lm = eimp * lam_face(qm, qc, Sm, sgm);
            di[j] -= 0.5 * gas::flux_jacobian(qc, Sm, sgm, g);
            di[j].diagonal().array() += lm;
            lo[j] = -0.5 * gas::flux_jacobian(qm, Sm, sgm, g);
            lo[j].diagonal().array() -= lm;
          }
          if (j + 1 < nj) {
            up[j] = 0.5 * gas::flux_jacobian(qp, Sp, sgp, g);
            up[j].diagonal().array() -= lp;
          }
          r[j] = rhs[cell(i, j, k)];
        }
        solve_block_tridiagonal(nj, lo.data(), di.data(), up.data(), r.data());
        for (int j = 0; j < nj; ++j) rhs[cell(i, j, k)] = a[cell(i, j, k)] * r[j];
      }
    // Sweep k: the conical layer is one cell, so a pointwise block solve.
#pragma omp for schedule(static)
    for (int j = 0; j < nj; ++j)
      for (int k = 0; k < nk; ++k)
        for (int i = 0; i < ni; ++i) {
          const State& qc = q(i, j, k);
          const Vec3 dS = grid_.face_k(i, j, k + 1) - grid_.face_k(i, j, k);
          const double dsg = (gfk(omega, i, j, k + 1) - gfk(omega, i, j, k));
          Block D = gas::flux_jacobian(qc, dS, dsg, g);
          const double V = grid_.volume(i, j, k);
          // Frame source Jacobian: V [omega x] on the momentum rows.
          D(2, 3) -= V * omega.x();
          D(3, 2) += V * omega.x();
          D.diagonal().array() += a[cell(i, j, k)];
          BlockFactor lu;
          lu.factor(D);
          lu.solve(rhs[cell(i, j, k)]);
        }
  }
}

double FlowSolver::steady_iteration(const RollState& s) {
  residual(s, R_);
  local_time_steps(s, dtau_);
  const long n = grid_.cells();
  double sum = 0.0;
  for (long c = 0; c < n; ++c) {
    diag_[c] = 0.0;
  }
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i) {
        const long c = cell(i, j, k);
        const double V = grid_.volume(i, j, k);
        diag_[c] = V / dtau_[c];
        const double rr = R_[c][0] / V;
        sum += rr * rr;
        dq_[c] = -R_[c];
      }
  implicit_solve(s, diag_, dq_);
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i) q(i, j, k) += dq_[cell(i, j, k)];
  return std::sqrt(sum / static_cast<double>(n));
}

SteadyReport FlowSolver::solve_steady(const RollState& s, const std::function<void(int, double)>& progress) {
  SteadyReport rep;
  for (int it = 0; it < options_.max_iters; ++it) {
    // Impulsive starts: ramp the CFL geometrically from 1 over the first iterations.
    cfl_now_ = options_.cfl_ramp > 0 && it < options_.cfl_ramp
                   ? std::min(options_.cfl, std::pow(options_.cfl, static_cast<double>(it) / options_.cfl_ramp))
                   : options_.cfl;
    const double r = steady_iteration(s);
    check_physical(it, r);
    if (it == 0) rep.residual_first = r;
    rep.residual_last = r;
    rep.history.push_back(r);
    rep.iterations = it + 1;
    if (progress) progress(it, r);
    if (r <= rep.residual_first * std::pow(10.0, -options_.residual_drop)) break;
  }
  return rep;
}

double FlowSolver::unsteady_step(double dt, const RollState& s_new) {
  return unsteady_step(dt, [&](int) { return s_new; });
}

void FlowSolver::begin_grid_motion() {
  if (moving_) return;
  moving_ = true;
  const long n = grid_.cells();
  vol_now_prev_.resize(n);
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i) vol_now_prev_[cell(i, j, k)] = grid_.volume(i, j, k);
  vol_n_ = vol_now_prev_;
  vol_nm1_ = vol_now_prev_;
  sweep_prev_ = SweptVolumes{};
  sweep_now_ = SweptVolumes{};
}

void FlowSolver::move_grid(std::vector<Vec3> points) {
  if (!moving_) throw std::logic_error("move_grid before begin_grid_motion");
  prev_points_ = grid_.points();
  grid_.move_points(std::move(points));
  swept_volumes(grid_, prev_points_, grid_.points(), sweep_now_);
}

void FlowSolver::restore(const Snapshot& s) {
  const size_t n = static_cast<size_t>(grid_.cells());
  if (s.q.size() != q_.size() || (s.have_history && (s.qn.size() != n || s.qnm1.size() != n)))
    throw std::invalid_argument("snapshot does not fit the grid");
  q_ = s.q;
  qn_ = s.qn;
  qnm1_ = s.qnm1;
  have_history_ = s.have_history;
  steps_ = s.steps;
  moving_ = s.moving;
  if (moving_) {
    vol_now_prev_ = s.vol_pending;
    vol_n_ = s.vol_n;
    vol_nm1_ = s.vol_nm1;
    sweep_prev_ = SweptVolumes{s.sweep_i, s.sweep_j, s.sweep_k};
    sweep_now_ = SweptVolumes{};
  }
}

double FlowSolver::unsteady_step(double dt, const std::function<RollState(int)>& frame) {
  const long n = grid_.cells();
  const int ni = grid_.ni(), nj = grid_.nj(), nk = grid_.nk();
  cfl_now_ = options_.cfl;
  if (!have_history_) {
    qn_.resize(n);
    qnm1_.resize(n);
  }
  // Shift time levels.
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const long c = cell(i, j, k);
        qnm1_[c] = have_history_ ? qn_[c] : q(i, j, k);
        qn_[c] = q(i, j, k);
      }
  const bool bdf2 = have_history_;
  const double c0 = bdf2 ? 1.5 : 1.0, c1 = bdf2 ? -2.0 : -1.0, c2 = bdf2 ? 0.5 : 0.0;
  if (moving_) {
    // Deforming grid: the volumes of the three levels, and face grid fluxes that
    // satisfy the BDF geometric conservation law exactly:
    //   c0 V^{n+1} + c1 V^n + c2 V^{n-1} = dt * sum_faces g_f.
    if (!have_history_) {
      vol_n_ = vol_now_prev_;
      vol_nm1_ = vol_now_prev_;
    } else {
      vol_nm1_ = vol_n_;
      vol_n_ = vol_now_prev_;
    }
    auto combine = [&](const std::vector<double>& now, const std::vector<double>& prev, std::vector<double>& g) {
      g.resize(now.size());
      for (size_t f = 0; f < now.size(); ++f)
        g[f] = bdf2 ? (1.5 * now[f] - 0.5 * (prev.empty() ? 0.0 : prev[f])) / dt : now[f] / dt;
    };
    combine(sweep_now_.i, sweep_prev_.i, gi_);
    combine(sweep_now_.j, sweep_prev_.j, gj_);
    combine(sweep_now_.k, sweep_prev_.k, gk_);
  }
  double r_first = 0.0, r_last = 0.0;
  for (int m = 0; m < options_.subiterations; ++m) {
    const RollState s_new = frame(m);
    residual(s_new, R_);
    local_time_steps(s_new, dtau_);
    double sum = 0.0;
    for (int k = 0; k < nk; ++k)
      for (int j = 0; j < nj; ++j)
        for (int i = 0; i < ni; ++i) {
          const long c = cell(i, j, k);
          const double V = grid_.volume(i, j, k);
          const State rs = moving_ ? State(R_[c] + (c0 * V * q(i, j, k) + c1 * vol_n_[c] * qn_[c] +
                                                   c2 * vol_nm1_[c] * qnm1_[c]) / dt)
                                   : State(R_[c] + V * (c0 * q(i, j, k) + c1 * qn_[c] + c2 * qnm1_[c]) / dt);
          diag_[c] = V / dtau_[c] + c0 * V / dt;
          dq_[c] = -rs;
          const double rr = rs[0] / V;
          sum += rr * rr;
        }
    const double r = std::sqrt(sum / static_cast<double>(n));
    if (m == 0) r_first = r;
    r_last = r;
    implicit_solve(s_new, diag_, dq_);
    for (int k = 0; k < nk; ++k)
      for (int j = 0; j < nj; ++j)
        for (int i = 0; i < ni; ++i) q(i, j, k) += dq_[cell(i, j, k)];
  }
  have_history_ = true;
  ++steps_;
  if (moving_) {
    // The grid has reached level n+1: its volumes become level n at the next step.
    for (int k = 0; k < nk; ++k)
      for (int j = 0; j < nj; ++j)
        for (int i = 0; i < ni; ++i) vol_now_prev_[cell(i, j, k)] = grid_.volume(i, j, k);
    std::swap(sweep_prev_, sweep_now_);
    sweep_now_.clear();
    std::fill(gi_.begin(), gi_.end(), 0.0);
    std::fill(gj_.begin(), gj_.end(), 0.0);
    std::fill(gk_.begin(), gk_.end(), 0.0);
  }
  check_physical(steps_, r_last);
  return r_first > 0.0 ? r_last / r_first : 0.0;
}

void FlowSolver::check_physical(long step, double residual) const {
  const double g = flow_.gamma;
  for (int k = 0; k < grid_.nk(); ++k)
    for (int j = 0; j < grid_.nj(); ++j)
      for (int i = 0; i < grid_.ni(); ++i) {
        const State& qc = q(i, j, k);
        const double p = gas::pressure(qc, g);
        if (!(qc.allFinite() && qc[0] > 0.0 && p > 0.0)) {
          std::ostringstream os;
          os << "flow diverged at step " << step << ": cell (" << i << ", " << j << ", " << k
             << ") has rho = " << qc[0] << ", p = " << p << " (residual " << residual << ")";
          throw DivergenceError(os.str(), step, residual);
        }
      }
}

Loads FlowSolver::loads(const RollState& s, const ReferenceValues& ref) const {
  (void)s;
  Loads L;
  const double pinf = flow_.p_inf();
  for (int i = 0; i < grid_.ni(); ++i) {
    const double pw = wall_pressure(i, 0);
    // The j = 0 face normal points away from the body, into the fluid.
    const Vec3 F = -(pw - pinf) * grid_.face_j(i, 0, 0);
    L.force += F;
    L.moment += grid_.face_centre_j(i, 0, 0).cross(F);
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

std::vector<WallPoint> FlowSolver::surface_cp() const {
  std::vector<WallPoint> out;
  const double pinf = flow_.p_inf(), q = flow_.q_inf();
  for (int i = 0; i < grid_.ni(); ++i) {
    const Vec3 c = grid_.face_centre_j(i, 0, 0);
    out.push_back({c.y() / c.x(), c.z() / c.x(), (wall_pressure(i, 0) - pinf) / q});
  }
  return out;
}

}  // namespace wr
