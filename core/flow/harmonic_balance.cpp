#include "core/flow/harmonic_balance.hpp"

#include <kinsol/kinsol.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <utility>

#include "core/flow/chunked_nvector.hpp"
#include "core/types.hpp"

namespace wr {

void HarmonicBalanceOptions::validate() const {
  if (harmonics < 1 || harmonics > 50)
    throw InputError("solver.harmonics",
                     "must lie in [1, 50] (2K + 1 instances), got " + std::to_string(harmonics));
  if (max_iters < 1) throw InputError("solver.harmonic_balance_iters", "must be >= 1");
  if (!(residual_drop > 0.0 && residual_drop < 16.0))
    throw InputError("solver.harmonic_balance_drop", "must lie in (0, 16) orders");
  if (!(cfl >= 0.0 && cfl <= 1000.0))
    throw InputError("solver.harmonic_balance_cfl",
                     "must lie in [0, 1000] (0: a quarter of the steady CFL)");
  if (anderson < 0 || anderson > 50)
    throw InputError("solver.harmonic_balance_anderson", "must lie in [0, 50] (0: none)");
}

Eigen::MatrixXd spectral_derivative(int n, double omega) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const int d = i - j;
      const double sign = (d % 2 == 0) ? 1.0 : -1.0;
      // Odd N: (w / 2) (-1)^d / sin(pi d / N); even N: (w / 2) (-1)^d / tan(pi d / N)
      // (the band-limited interpolant with the Nyquist harmonic a cosine).
      D(i, j) = 0.5 * omega * sign / (n % 2 != 0 ? std::sin(kPi * d / n) : std::tan(kPi * d / n));
    }
  return D;
}

double trigonometric_interpolate(const std::vector<double>& f, double omega, double t) {
  const int n = static_cast<int>(f.size()), K = (n - 1) / 2;
  const bool even = n % 2 == 0;
  const double T = 2.0 * kPi / omega;
  double v = 0.0;
  for (int m = 0; m < n; ++m) {
    const double tm = m * T / n;
    double w = 0.0;
    for (int k = 1; k <= K; ++k) w += std::cos(k * omega * (t - tm));
    // Even N: the Nyquist harmonic N / 2 once, as a cosine.
    const double nyquist = even ? std::cos(0.5 * n * omega * (t - tm)) : 0.0;
    v += (1.0 + 2.0 * w + nyquist) / n * f[static_cast<size_t>(m)];
  }
  return v;
}

double HarmonicBalanceReport::drop() const {
  return residual_first > 0.0 && residual_last > 0.0 ? std::log10(residual_first / residual_last)
                                                     : 0.0;
}

HarmonicBalance::HarmonicBalance(const Grid& grid, const FlowConditions& flow,
                                 const SolverOptions& solver, const FlowSolver& start,
                                 std::function<RollState(double)> motion, double omega,
                                 const HarmonicBalanceOptions& options,
                                 const std::function<std::vector<Vec3>(double)>& deform)
    : omega_(omega), options_(options) {
  options_.validate();
  if (!(omega > 0.0))
    throw InputError("motion.frequency",
                     "harmonic balance needs a periodic motion (frequency > 0)");
  half_wave_ = solver.impose_symmetry;
  if (half_wave_) {
    if (grid.ni() % 2 != 0)
      throw InputError("solver.impose_symmetry", "needs an even number of cells around (grid.ni)");
  }
  // Half-wave symmetric: N = 2K + 2 instances, the second half the mirror images of the
  // first (t_{n + N/2} = t_n + T/2 exactly), so K + 1 are solved.
  const int K = options_.harmonics;
  const int n = half_wave_ ? 2 * K + 2 : 2 * K + 1;
  solved_ = half_wave_ ? K + 1 : n;
  D_ = spectral_derivative(n, omega);
  // e^{i 2 pi k m / N}: the instances' Fourier factors, k = 0 .. N / 2.
  const int kmax = n / 2;
  cs_.resize(static_cast<size_t>(n) * (kmax + 1));
  sn_.resize(cs_.size());
  for (int k = 0; k <= kmax; ++k)
    for (int m = 0; m < n; ++m) {
      const bool nyquist = n % 2 == 0 && k == kmax;  // exactly (-1)^m and 0
      cs_[static_cast<size_t>(k * n + m)] =
          nyquist ? (m % 2 == 0 ? 1.0 : -1.0) : std::cos(2.0 * kPi * k * m / n);
      sn_[static_cast<size_t>(k * n + m)] = nyquist ? 0.0 : std::sin(2.0 * kPi * k * m / n);
    }
  q_.resize(static_cast<size_t>(n));
  const FlowSolver::Snapshot s0 = start.snapshot();
  for (int m = 0; m < n; ++m) {
    const double t = m * (2.0 * kPi / omega) / n;
    times_.push_back(t);
    frames_.push_back(motion(t));
    solvers_.push_back(std::make_unique<FlowSolver>(grid, flow, solver));
    FlowSolver::Snapshot s = s0;
    s.have_history = false;
    s.qn.clear();
    s.qnm1.clear();
    solvers_.back()->restore(s);
  }
  if (deform) {
    // Each instance's points, and their velocities: the spectral derivative of the
    // displacements from `grid` (a component that never moves has exactly zero rate).
    // Held half-wave symmetric, the second half's grids are the exact mirror images of
    // the first's (point i of a ring to point ni/2 - i, y -> -y), as their flows are.
    std::vector<std::vector<Vec3>> X(static_cast<size_t>(n));
    for (int m = 0; m < solved_; ++m)
      X[static_cast<size_t>(m)] = deform(times_[static_cast<size_t>(m)]);
    for (int m = solved_; m < n; ++m) {
      const std::vector<Vec3>& Xs = X[static_cast<size_t>(m - solved_)];
      std::vector<Vec3>& Xm = X[static_cast<size_t>(m)];
      Xm.resize(Xs.size());
      const int ni = grid.ni();
      for (int k = 0; k < grid.nk() + 1; ++k)
        for (int j = 0; j <= grid.nj(); ++j)
          for (int i = 0; i < ni; ++i) {
            const Vec3& q = Xs[static_cast<size_t>(grid.point_index(ni / 2 - i, j, k))];
            Xm[static_cast<size_t>(grid.point_index(i, j, k))] = Vec3(q.x(), -q.y(), q.z());
          }
    }
    const std::vector<Vec3>& X0 = grid.points();
    for (int m = 0; m < n; ++m) {
      std::vector<Vec3> v(X0.size(), Vec3::Zero());
      for (int l = 0; l < n; ++l) {
        if (l == m) continue;
        const double d = D_(m, l);
        const std::vector<Vec3>& Xl = X[static_cast<size_t>(l)];
        for (size_t p = 0; p < v.size(); ++p) v[p] += d * (Xl[p] - X0[p]);
      }
      solvers_[static_cast<size_t>(m)]->set_instance_motion(X[static_cast<size_t>(m)], v);
    }
  }
}

void HarmonicBalance::start_from(const HarmonicBalance& previous) {
  const int n = instances();
  if (previous.instances() != n ||
      previous.solver(0).grid().cells() != solvers_.front()->grid().cells())
    throw std::invalid_argument("HarmonicBalance::start_from: the instances do not fit");
  for (int m = 0; m < n; ++m) {
    previous.solver(m).interior_state(q_[static_cast<size_t>(m)]);
    solvers_[static_cast<size_t>(m)]->set_interior_state(q_[static_cast<size_t>(m)]);
  }
}

double HarmonicBalance::iterate(double cfl, int it) {
  const int n = instances(), ns = solved_, K = options_.harmonics;
  const Grid& grid = solvers_.front()->grid();
  const int ni = grid.ni(), nj = grid.nj();
  std::vector<std::vector<State>>& q = q_;
  for (int m = 0; m < ns; ++m)
    solvers_[static_cast<size_t>(m)]->interior_state(q[static_cast<size_t>(m)]);
  if (half_wave_) mirror_images();
  const long cells = static_cast<long>(q.front().size());
  double r = 0.0;
  for (int i = 0; i < ns; ++i) {
    source_.resize(static_cast<size_t>(cells));  // every cell is written below
    std::vector<State>& source = source_;
#pragma omp parallel for schedule(static)
    for (long c = 0; c < cells; ++c) {
      State acc = State::Zero();
      for (int m = 0; m < n; ++m)
        if (m != i) acc += D_(i, m) * q[static_cast<size_t>(m)][static_cast<size_t>(c)];
      source[static_cast<size_t>(c)] = acc;
    }
    const double ri = solvers_[static_cast<size_t>(i)]->harmonic_balance_residual(
        frames_[static_cast<size_t>(i)], source, cfl);
    if (!(ri <= r)) r = ri;  // a NaN kept, not lost to std::max
  }
  if (!std::isfinite(r)) {
    std::ostringstream os;
    os << "harmonic balance diverged at iteration " << it << " (residual " << r << ")";
    throw DivergenceError(os.str(), it, r);
  }
  // The spectral factor, per cell: (a I + V D) y = rhs over the instances, diagonal in
  // the harmonics (D's eigenvalues i k omega; 0 for an even N's Nyquist harmonic); then
  // (a + A_n) dq_n = a y_n per instance (approximate factorisation; a = the largest
  // V / dtau of the instances).  Half-wave symmetric, the second half's right-hand sides
  // at a cell are the mirror images of the first half's at its mirror cell; the operator
  // commutes with that shift and mirror, so the mirror cell's first half is the mirror
  // image of this cell's second half: one solve a pair.
  const int kmax = n / 2;
  const bool even = n % 2 == 0;
#pragma omp parallel for schedule(static)
  for (long c = 0; c < cells; ++c) {
    const int ci = static_cast<int>(c % ni), cj = static_cast<int>((c / ni) % nj),
              ck = static_cast<int>(c / (static_cast<long>(ni) * nj));
    const long cm = half_wave_ ? c - ci + grid.mirror_i(ci) : c;
    if (cm < c) continue;  // solved with its mirror
    const double V = grid.volume(ci, cj, ck);
    double a = 0.0;
    for (int m = 0; m < ns; ++m) {
      const std::vector<double>& d = solvers_[static_cast<size_t>(m)]->diagonal();
      a = std::max({a, d[static_cast<size_t>(c)], d[static_cast<size_t>(cm)]});
    }
    // The pseudo-time step held to dtau K omega <= 1/2: where the spectral term
    // dominates, the factorisation's error V D a^-1 A stalls the iteration.
    a = std::max(a, 2.0 * K * omega_ * V);
    double b[kMaxInstances][5];
    for (int m = 0; m < n; ++m) {
      const bool mirrored = m >= ns;
      const State& v = solvers_[static_cast<size_t>(mirrored ? m - ns : m)]
                           ->increment()[static_cast<size_t>(mirrored ? cm : c)];
      for (int e = 0; e < 5; ++e) b[m][e] = mirrored && e == 2 ? -v[e] : v[e];
    }
    for (int e = 0; e < 5; ++e) {
      double re[kMaxInstances / 2 + 1], im[kMaxInstances / 2 + 1];
      for (int k = 0; k <= kmax; ++k) {
        double br = 0.0, bi = 0.0;
        for (int m = 0; m < n; ++m) {
          br += b[m][e] * cs_[static_cast<size_t>(k * n + m)];
          bi -= b[m][e] * sn_[static_cast<size_t>(k * n + m)];
        }
        br /= n;
        bi /= n;
        // divide by a + i k omega V (an even N's Nyquist harmonic: by a)
        const double dr = a, di = even && k == kmax ? 0.0 : k * omega_ * V, den = dr * dr + di * di;
        re[k] = (br * dr + bi * di) / den;
        im[k] = (bi * dr - br * di) / den;
      }
      for (int m = 0; m < n; ++m) {
        double y = re[0];
        for (int k = 1; k <= kmax; ++k) {
          const double w = even && k == kmax ? 1.0 : 2.0;
          y += w * (re[k] * cs_[static_cast<size_t>(k * n + m)] -
                    im[k] * sn_[static_cast<size_t>(k * n + m)]);
        }
        b[m][e] = a * y;  // b's column e is read no more
      }
    }
    for (int m = 0; m < ns; ++m) {
      State& v = solvers_[static_cast<size_t>(m)]->increment()[static_cast<size_t>(c)];
      for (int e = 0; e < 5; ++e) v[e] = b[m][e];
      solvers_[static_cast<size_t>(m)]->diagonal()[static_cast<size_t>(c)] = a;
      if (cm == c) continue;
      State& w = solvers_[static_cast<size_t>(m)]->increment()[static_cast<size_t>(cm)];
      for (int e = 0; e < 5; ++e) w[e] = e == 2 ? -b[m + ns][e] : b[m + ns][e];
      solvers_[static_cast<size_t>(m)]->diagonal()[static_cast<size_t>(cm)] = a;
    }
  }
  for (int i = 0; i < ns; ++i) {
    FlowSolver& s = *solvers_[static_cast<size_t>(i)];
    s.harmonic_balance_update(frames_[static_cast<size_t>(i)]);
  }
  for (int i = 0; i < ns; ++i) solvers_[static_cast<size_t>(i)]->check_physical(it, r);
  return r;
}

void HarmonicBalance::mirror_images() {
  // q_{m + N/2} = mirror(q_m): the mirror cell across the plane of symmetry, its side
  // momentum reversed.
  const int ns = solved_;
  const Grid& grid = solvers_.front()->grid();
  const int ni = grid.ni();
  const long cells = static_cast<long>(q_.front().size());
  for (int m = 0; m < ns; ++m) q_[static_cast<size_t>(m + ns)].resize(static_cast<size_t>(cells));
#pragma omp parallel for schedule(static)
  for (long c = 0; c < cells; ++c) {
    const int ci = static_cast<int>(c % ni);
    const long cm = c - ci + grid.mirror_i(ci);
    for (int m = 0; m < ns; ++m) {
      State s = q_[static_cast<size_t>(m)][static_cast<size_t>(cm)];
      s[2] = -s[2];
      q_[static_cast<size_t>(m + ns)][static_cast<size_t>(c)] = s;
    }
  }
}

void HarmonicBalance::set_mirror_instances() {
  if (!half_wave_) return;
  for (int m = 0; m < solved_; ++m)
    solvers_[static_cast<size_t>(m)]->interior_state(q_[static_cast<size_t>(m)]);
  mirror_images();
  for (int m = solved_; m < instances(); ++m)
    solvers_[static_cast<size_t>(m)]->set_interior_state(q_[static_cast<size_t>(m)]);
}

namespace {

// KINSOL's fixed-point function for the Anderson-accelerated iteration: u -> the
// instances' fields after one pseudo-time iteration from u.
struct AndersonData {
  std::function<double(int)> step;  // one iteration from the solvers' state; the residual
  std::function<void(const double*)> load;
  std::function<void(double*)> store;
  std::function<bool()> physical;  // every instance's loaded state (rho, p > 0, finite)
  int it = 0;
  int fault_at = -1;  // HarmonicBalanceOptions::anderson_fault_at
  bool done = false;
  bool breakdown = false;    // KINSOL's combination came back not finite or not physical
  std::vector<double> last;  // the last image (a finite field to restart from)
  std::exception_ptr error;
};

int anderson_map(N_Vector u, N_Vector g, void* user) {
  auto* d = static_cast<AndersonData*>(user);
  try {
    const double* in = N_VGetArrayPointer(u);
    const long size = N_VGetLength(u);
    d->load(in);
    if (d->it == d->fault_at || !d->physical()) {  // not finite, or rho or p not positive somewhere
      d->breakdown = true;
      return -1;
    }
    const bool done = d->step(d->it++) <= 0.0;
    double* out = N_VGetArrayPointer(g);
    d->store(out);
    d->last.assign(out, out + size);
    if (done) {
      d->done = true;
      return -1;  // ends KINSol: the iteration has met its own criterion
    }
  } catch (...) {
    d->error = std::current_exception();
    return -1;
  }
  return 0;
}

void quiet(int, const char*, const char*, char*, void*) {}

}  // namespace

HarmonicBalanceReport HarmonicBalance::solve(const std::function<void(int, double)>& progress,
                                             const std::atomic<bool>* stop, bool* interrupted) {
  if (interrupted) *interrupted = false;
  HarmonicBalanceReport rep;
  const int n = solved_;  // the unknowns: the solved instances (half-wave: the first half)
  // A quarter of the steady CFL by default: the spectral factor is factored apart from
  // the flow's, and that error grows with dtau (at the central scheme's 20 the
  // iteration diverges; 10 stalls on 64 x 64 at some frequencies; 5 converges at 1-8).
  const double cap =
      options_.cfl > 0.0 ? options_.cfl : 0.25 * solvers_.front()->options().effective_cfl();
  auto cfl_at = [&](int it) {
    return options_.cfl_ramp > 0 && it < options_.cfl_ramp
               ? std::min(cap, std::pow(cap, static_cast<double>(it) / options_.cfl_ramp))
               : cap;
  };
  bool stopped = false;
  // One iteration and its bookkeeping; false when the iteration should end.
  auto step = [&](int it) {
    const double r = iterate(cfl_at(it), it);
    if (rep.history.empty()) rep.residual_first = r;
    rep.residual_last = r;
    rep.history.push_back(r);
    rep.iterations = it + 1;
    if (progress) progress(it, r);
    const double goal = options_.residual_target > 0.0
                            ? options_.residual_target
                            : rep.residual_first * std::pow(10.0, -options_.residual_drop);
    if (r <= goal) return false;
    if (stop && stop->load()) {
      stopped = true;
      return false;
    }
    return it + 1 < options_.max_iters;
  };
  // The plain iteration through the CFL ramp (and throughout without acceleration).
  const int plain = options_.anderson > 0
                        ? std::min(options_.max_iters, std::max(options_.cfl_ramp, 1))
                        : options_.max_iters;
  int it = 0;
  bool more = true;
  while (more && it < plain) more = step(it++);
  if (more && options_.anderson > 0) {
    // Anderson acceleration of the same fixed-point iteration (KINSOL's fixed-point
    // solver): each new field a combination of the last `anderson` iterates' images
    // that minimises the increment.  The states are the instances' conserved variables.
    const Grid& grid = solvers_.front()->grid();
    const long cells = grid.cells(), size = static_cast<long>(n) * cells * 5;
    SUNContext ctx = nullptr;
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNDIALS context");
    N_Vector u = new_chunked_vector(size, ctx), scale = new_chunked_vector(size, ctx);
    if (!u || !scale) throw std::runtime_error("SUNDIALS vectors for the Anderson acceleration");
    N_VConst(1.0, scale);
    AndersonData data;
    data.it = it;
    data.fault_at = options_.anderson_fault_at;
    data.step = [&](int k) { return step(k) ? 1.0 : 0.0; };
    // The instances' interior states straight into (and out of) KINSOL's vectors.
    data.store = [&](double* out) {
      for (int m = 0; m < n; ++m)
        solvers_[static_cast<size_t>(m)]->interior_state(out + static_cast<long>(m) * cells * 5);
    };
    data.load = [&](const double* in) {
      for (int m = 0; m < n; ++m)
        solvers_[static_cast<size_t>(m)]->set_interior_state(in + static_cast<long>(m) * cells * 5);
    };
    data.physical = [&] {
      for (int m = 0; m < n; ++m)
        if (!solvers_[static_cast<size_t>(m)]->non_physical_cell().empty()) return false;
      return true;
    };
    data.store(N_VGetArrayPointer(u));
    // A combination that comes back not finite or not physical (an extrapolation past
    // zero pressure somewhere, or the least-squares problem of nearly dependent
    // increments) ends the acceleration: the plain iteration finishes from the last
    // image.  (Restarting the acceleration with an empty history instead broke down
    // again and again on the case that showed it: docs/validation.md section 32.)
    void* kmem = KINCreate(ctx);
    KINSetErrHandlerFn(kmem, quiet, nullptr);
    KINSetMAA(kmem, options_.anderson);
    KINInit(kmem, anderson_map, u);
    KINSetUserData(kmem, &data);
    KINSetNumMaxIters(kmem, options_.max_iters - it + 1);
    // The iteration's own criterion ends it (anderson_map); KINSOL's test off (0 would
    // be its default, about 6e-6 in the increment).
    KINSetFuncNormTol(kmem, std::numeric_limits<double>::min());
    KINSetPrintLevel(kmem, 0);
    KINSol(kmem, u, KIN_FP, scale, scale);
    KINFree(&kmem);
    if (!data.error && !data.done && data.breakdown) {
      rep.anderson_breakdowns = 1;
      data.load(data.last.data());
      for (bool go = true; go;) go = step(data.it++);
    }
    N_VDestroy(u);
    N_VDestroy(scale);
    SUNContext_Free(&ctx);
    if (data.error) std::rethrow_exception(data.error);
  }
  set_mirror_instances();
  if (stopped && interrupted) *interrupted = true;
  return rep;
}

}  // namespace wr

namespace wr {

FreeCycle free_cycle_at_amplitude(
    const std::function<std::pair<double, double>(double, double)>& derivatives, double inertia,
    double stiffness, double amplitude, double w0, double tolerance, int max_evaluations) {
  FreeCycle fc;
  fc.amplitude = amplitude;
  auto g = [&](double w, double& cr_theta, double& cr_thetadot) {
    const auto d = derivatives(amplitude, w);
    cr_theta = d.first;
    cr_thetadot = d.second;
    ++fc.evaluations;
    fc.frequencies.push_back(w);
    fc.amplitudes.push_back(amplitude);
    return inertia * w * w - stiffness + cr_theta;
  };
  double t0 = 0.0, d0 = 0.0;
  double x0 = w0, g0 = g(x0, t0, d0);
  // The fixed-point step w^2 = (k - Cr_theta) / I for the second point.
  if (stiffness - t0 <= 0.0)
    throw InputError("dynamics.cycle_amplitude_deg",
                     "no restoring moment at this amplitude (k - Cr_theta <= 0): no cycle to find");
  double x1 = std::sqrt((stiffness - t0) / inertia), t1 = 0.0, d1 = 0.0;
  if (std::abs(x1 - x0) < tolerance * x0) x1 = x0 * (1.0 + 10.0 * tolerance);
  double g1 = g(x1, t1, d1);
  while (fc.evaluations < max_evaluations) {
    if (std::abs(x1 - x0) <= tolerance * std::abs(x1) || g1 == 0.0) {
      fc.converged = true;
      break;
    }
    const double x2 = g1 != g0 ? x1 - g1 * (x1 - x0) / (g1 - g0) : x1;
    x0 = x1;
    g0 = g1;
    x1 = std::max(0.05 * x0, x2);  // stay at positive frequencies
    g1 = g(x1, t1, d1);
  }
  if (!fc.converged && std::abs(x1 - x0) <= tolerance * std::abs(x1)) fc.converged = true;
  fc.frequency = x1;
  fc.Cr_theta = t1;
  fc.Cr_thetadot = d1;
  fc.damping = d1;  // lambda w A = c2 = A w Cr_thetadot
  return fc;
}

FreeCycle free_cycle_at_damping(
    const std::function<std::pair<double, double>(double, double)>& derivatives, double inertia,
    double stiffness, double damping, double A0, double w0, double tolerance, int max_evaluations) {
  FreeCycle fc;
  const double A_max = 0.5 * kPi;
  std::vector<double> seen;  // Cr_thetadot of every flow solve
  auto F = [&](const Eigen::Vector2d& x, double& cr_theta, double& cr_thetadot) {
    const auto d = derivatives(x(0), x(1));
    cr_theta = d.first;
    cr_thetadot = d.second;
    seen.push_back(d.second);
    ++fc.evaluations;
    fc.amplitudes.push_back(x(0));
    fc.frequencies.push_back(x(1));
    return Eigen::Vector2d(inertia * x(1) * x(1) - stiffness + cr_theta, cr_thetadot - damping);
  };
  auto refuse = [&](const Eigen::Vector2d& x, const char* why, bool vanishes = false) {
    std::ostringstream os;
    os << "no limit cycle of damping " << damping << " found from amplitude " << A0 * 180.0 / kPi
       << " deg: " << why << " (amplitude " << x(0) * 180.0 / kPi << " deg, frequency " << x(1)
       << ")";
    if (vanishes) throw NoLimitCycle("dynamics.damping", os.str());
    throw InputError("dynamics.damping", os.str());
  };
  Eigen::Vector2d x(A0, w0);
  double t = 0.0, d = 0.0;
  Eigen::Vector2d f = F(x, t, d);
  // The frequency first, at the start amplitude: the roll's balance F1 = I w^2 - k +
  // Cr_theta(A0, w) = 0 by a secant in w from the update w <- sqrt((k - Cr_theta) / I)
  // (Cr_theta as the last flow solve gave it), when the update moves w by 5 % or more,
  // then while a step moves it by more than 2 %.
  // A start frequency far off (the flaps' stiffness, a poor guess) otherwise sends
  // Broyden's first steps far in amplitude.  The last two solves give the Jacobian's
  // frequency column.
  Eigen::Matrix2d J;
  bool have_w_column = false;
  {
    Eigen::Vector2d xp = x, fp = f;
    for (int pass = 0; pass < 4 && fc.evaluations + 4 < max_evaluations; ++pass) {
      double wn = 0.0;
      if (pass == 0) {
        const double w2 = (stiffness - t) / inertia;
        if (!(w2 > 0.0)) break;
        wn = std::sqrt(w2);
      } else {
        const double slope = (f(0) - fp(0)) / (x(1) - xp(1));
        if (!(std::abs(slope) > 0.0)) break;
        wn = x(1) - f(0) / slope;
      }
      wn = std::clamp(wn, 0.5 * x(1), 2.0 * x(1));
      // Broyden's own steps take a frequency a few per cent off; a start 5 % off or more
      // is corrected here, then each step to 2 %.
      if (std::abs(wn - x(1)) <= (pass == 0 ? 0.05 : 0.02) * x(1)) break;
      xp = x;
      fp = f;
      x(1) = wn;
      f = F(x, t, d);
      J.col(1) = (f - fp) / (x(1) - xp(1));
      have_w_column = true;
    }
  }
  // The rest of the first Jacobian by forward differences.
  for (int c = 0; c < (have_w_column ? 1 : 2); ++c) {
    Eigen::Vector2d xq = x;
    const double h = 0.03 * x(c);
    xq(c) += h;
    double tq = 0.0, dq = 0.0;
    J.col(c) = (F(xq, tq, dq) - f) / h;
  }
  while (fc.evaluations < max_evaluations) {
    if (std::abs(J.determinant()) < 1e-300)
      refuse(x, "the balance does not depend on the amplitude");
    Eigen::Vector2d dx = -J.partialPivLu().solve(f);
    // A step at most half the amplitude and a fifth of the frequency.
    const double scale = std::min({1.0, 0.5 * x(0) / std::max(std::abs(dx(0)), 1e-300),
                                   0.2 * x(1) / std::max(std::abs(dx(1)), 1e-300)});
    dx *= scale;
    const Eigen::Vector2d xn = x + dx;
    if (!(xn(0) > 1e-2 * A0) || xn(0) > A_max)
      refuse(xn,
             xn(0) > A_max
                 ? "the amplitude grows past 90 deg"
                 : "the amplitude falls to zero (a damping above the onset value has no cycle)",
             !(xn(0) > A_max));
    double tn = 0.0, dn = 0.0;
    const Eigen::Vector2d fn = F(xn, tn, dn);
    // Broyden's rank-one update.
    J += (fn - f - J * dx) * dx.transpose() / dx.squaredNorm();
    x = xn;
    f = fn;
    t = tn;
    d = dn;
    // The amplitude to `tolerance` relative or to 0.01 deg: near onset the balance is flat
    // in A, and the flow solves' scatter in Cr_thetadot (about 1e-5) moves A by more than
    // the relative step there.
    const double A_floor = 0.01 * kPi / 180.0;
    if (std::abs(dx(0)) <= std::max(tolerance * x(0), A_floor) &&
        std::abs(dx(1)) <= tolerance * x(1)) {
      fc.converged = true;
      break;
    }
  }
  if (!fc.converged) {
    // Not converged, but the iteration went down to a quarter of the start amplitude or
    // less, and the damping at the smallest amplitude it met lies below the one sought:
    // the small-amplitude onset value lies below it, so the upright wing is stable and no
    // cycle grows from it (the balance is flat there, and its scatter turns the steps
    // back before the amplitude reaches zero).
    const auto smallest = std::min_element(fc.amplitudes.begin(), fc.amplitudes.end());
    const double d_small = seen[static_cast<size_t>(smallest - fc.amplitudes.begin())];
    if (*smallest <= 0.25 * A0 && d_small < damping) {
      std::ostringstream why;
      why << "the damping at the smallest amplitude met (" << *smallest * 180.0 / kPi << " deg), "
          << d_small << ", lies below the one sought: a damping above the "
          << "small-amplitude onset value has no cycle";
      refuse(x, why.str().c_str(), true);
    }
    std::ostringstream why;
    why << "not converged in " << fc.evaluations << " flow solves; the largest damping met, "
        << *std::max_element(seen.begin(), seen.end())
        << ", lies below the one sought when it exceeds the onset value";
    refuse(x, why.str().c_str());
  }
  fc.amplitude = x(0);
  fc.frequency = x(1);
  fc.Cr_theta = t;
  fc.Cr_thetadot = d;
  fc.damping = d;  // the sustaining damping at the solution (= the given one when converged)
  return fc;
}

void add_roll_harmonics(FreeCycle& c, const std::vector<double>& moment, double inertia,
                        double damping, double stiffness, bool odd_only,
                        const std::vector<std::complex<double>>* flap, double coupling) {
  const int N = static_cast<int>(moment.size()), K = (N - 1) / 2;
  const double w = c.frequency;
  c.harmonic_cos.assign(static_cast<size_t>(K + 1), 0.0);
  c.harmonic_sin.assign(static_cast<size_t>(K + 1), 0.0);
  c.harmonic_amplitudes.assign(static_cast<size_t>(K + 1), 0.0);
  for (int n = 2; n <= K; ++n) {
    if (odd_only && n % 2 == 0) continue;
    // C_n(t) = a cos(n w t) + b sin(n w t) = Re((a - i b) e^{i n w t}) at t_m = m T / N.
    double a = 0.0, b = 0.0;
    for (int m = 0; m < N; ++m) {
      const double ph = 2.0 * kPi * n * m / N;
      a += 2.0 * moment[static_cast<size_t>(m)] * std::cos(ph) / N;
      b += 2.0 * moment[static_cast<size_t>(m)] * std::sin(ph) / N;
    }
    // The flaps' reaction coupling (n w)^2 theta21_n, theta21_n = Re F_n sin + Im F_n cos.
    if (flap && static_cast<size_t>(n) < flap->size()) {
      const std::complex<double> F = (*flap)[static_cast<size_t>(n)];
      const double r = coupling * n * n * w * w;
      a += r * F.imag();
      b += r * F.real();
    }
    const std::complex<double> Theta =
        std::complex<double>(a, -b) /
        std::complex<double>(stiffness - inertia * n * n * w * w, damping * n * w);
    c.harmonic_cos[static_cast<size_t>(n)] = Theta.real();
    c.harmonic_sin[static_cast<size_t>(n)] = -Theta.imag();
    c.harmonic_amplitudes[static_cast<size_t>(n)] = std::abs(Theta);
  }
  double lo = 0.0, hi = 0.0;
  const int samples = 64 * (K + 1);
  for (int s = 0; s < samples; ++s) {
    const double th = cycle_roll(c, 2.0 * kPi / w * s / samples).theta;
    lo = s == 0 ? th : std::min(lo, th);
    hi = s == 0 ? th : std::max(hi, th);
  }
  c.peak_amplitude = 0.5 * (hi - lo);
  c.theta_max = hi;
  c.theta_min = lo;
}

RollState cycle_roll(const FreeCycle& c, double t, double* acceleration) {
  const double w = c.frequency;
  RollState s{c.amplitude * std::sin(w * t), c.amplitude * w * std::cos(w * t)};
  double acc = -c.amplitude * w * w * std::sin(w * t);
  for (size_t n = 2; n < c.harmonic_cos.size(); ++n) {
    const double nw = static_cast<double>(n) * w, a = c.harmonic_cos[n], b = c.harmonic_sin[n];
    s.theta += a * std::cos(nw * t) + b * std::sin(nw * t);
    s.rate += nw * (-a * std::sin(nw * t) + b * std::cos(nw * t));
    acc -= nw * nw * (a * std::cos(nw * t) + b * std::sin(nw * t));
  }
  if (acceleration) *acceleration = acc;
  return s;
}

}  // namespace wr
