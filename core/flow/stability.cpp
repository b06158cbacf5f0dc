#include "core/flow/stability.hpp"

// GCC 12 reports a use-after-free inside Eigen's aligned_free as inlined into
// Spectra's Hessenberg eigensolver (a known false positive of -Wuse-after-free).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuse-after-free"
#include <Spectra/GenEigsSolver.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wr {

namespace {

// Spectra's operator concept around a std::function.
class FunctionOp {
 public:
  using Scalar = double;
  FunctionOp(int n, const std::function<void(const double*, double*)>& f) : n_(n), f_(f) {}
  Eigen::Index rows() const { return n_; }
  Eigen::Index cols() const { return n_; }
  void perform_op(const double* x, double* y) const { f_(x, y); }

 private:
  int n_;
  const std::function<void(const double*, double*)>& f_;
};

}  // namespace

// The warning fires where Spectra's templates are instantiated (below) as well.
ArnoldiResult leading_eigenpairs(int n, const std::function<void(const double*, double*)>& apply,
                                 const ArnoldiOptions& o, const std::vector<double>& start) {
  if (o.eigenvalues < 1)
    throw std::invalid_argument("leading_eigenpairs: eigenvalues must be >= 1");
  if (!(o.krylov >= o.eigenvalues + 2 && o.krylov <= n))
    throw std::invalid_argument(
        "leading_eigenpairs: the Krylov size must lie in [eigenvalues + 2, n]");
  if (!start.empty() && static_cast<int>(start.size()) != n)
    throw std::invalid_argument("leading_eigenpairs: the start vector has the wrong size");
  int operations = 0;
  const std::function<void(const double*, double*)> counted = [&](const double* x, double* y) {
    ++operations;
    apply(x, y);
  };
  FunctionOp op(n, counted);
  Spectra::GenEigsSolver<FunctionOp> eigs(op, o.eigenvalues, o.krylov);
  if (start.empty())
    eigs.init();
  else
    eigs.init(start.data());
  eigs.compute(Spectra::SortRule::LargestMagn, o.max_restarts, o.tolerance);
  ArnoldiResult r;
  r.restarts = static_cast<int>(eigs.num_iterations());
  r.converged = eigs.info() == Spectra::CompInfo::Successful;
  const Eigen::VectorXcd mu = eigs.eigenvalues();
  const Eigen::MatrixXcd v = eigs.eigenvectors();
  std::vector<double> xr(static_cast<size_t>(n)), xi(static_cast<size_t>(n)), yr(xr.size()),
      yi(xr.size());
  for (Eigen::Index m = 0; m < mu.size(); ++m) {
    r.values.push_back(mu[m]);
    std::vector<std::complex<double>> vec(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) vec[static_cast<size_t>(i)] = v(i, m);
    // The pair's residual ||A v - mu v|| (v of unit norm), A applied to both parts.
    for (int i = 0; i < n; ++i) {
      xr[static_cast<size_t>(i)] = v(i, m).real();
      xi[static_cast<size_t>(i)] = v(i, m).imag();
    }
    apply(xr.data(), yr.data());
    const bool complex_pair = std::abs(mu[m].imag()) > 0.0;
    if (complex_pair) apply(xi.data(), yi.data());
    double res = 0.0;
    for (int i = 0; i < n; ++i) {
      const std::complex<double> av(yr[static_cast<size_t>(i)],
                                    complex_pair ? yi[static_cast<size_t>(i)] : 0.0);
      res += std::norm(av - mu[m] * v(i, m));
    }
    r.residuals.push_back(std::sqrt(res));
    r.vectors.push_back(std::move(vec));
  }
  r.operations = operations;
  return r;
}

void FlowStabilityOptions::validate() const {
  if (modes < 0 || modes > 20)
    throw InputError("stability.modes", "must lie in [0, 20], got " + std::to_string(modes));
  if (modes == 0) return;
  if (!(horizon > 0.0 && horizon <= 100.0))
    throw InputError("stability.horizon", "must lie in (0, 100], got " + std::to_string(horizon));
  if (!(dt > 0.0 && dt <= horizon))
    throw InputError("stability.dt",
                     "must lie in (0, stability.horizon], got " + std::to_string(dt));
  if (krylov != 0 && (krylov < modes + 2 || krylov > 200))
    throw InputError("stability.krylov", "must be 0 (automatic) or lie in [modes + 2, 200], got " +
                                             std::to_string(krylov));
  if (max_restarts < 1 || max_restarts > 1000)
    throw InputError("stability.max_restarts",
                     "must lie in [1, 1000], got " + std::to_string(max_restarts));
  if (!(tolerance > 0.0 && tolerance < 0.1))
    throw InputError("stability.tolerance",
                     "must lie in (0, 0.1), got " + std::to_string(tolerance));
  if (!(epsilon >= 1e-10 && epsilon <= 1e-3))
    throw InputError("stability.epsilon",
                     "must lie in [1e-10, 1e-3], got " + std::to_string(epsilon));
}

int FlowStabilityOptions::steps() const {
  return std::max(1, static_cast<int>(std::lround(horizon / dt)));
}

std::vector<int> mirror_cells(const Grid& g) {
  const int ni = g.ni();
  if (ni % 2 != 0) throw std::invalid_argument("mirror_cells: an odd number of cells around");
  std::vector<int> m(static_cast<size_t>(ni));
  for (int i = 0; i < ni; ++i) m[static_cast<size_t>(i)] = g.mirror_i(i);
  double scale = 0.0, worst = 0.0;
  for (int k = 0; k < g.nk(); ++k)
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < ni; ++i) {
        const Vec3& a = g.centroid(i, j, k);
        const Vec3& b = g.centroid(m[static_cast<size_t>(i)], j, k);
        scale = std::max(scale, a.norm());
        worst = std::max(worst, (a - Vec3(b.x(), -b.y(), b.z())).norm());
      }
  if (worst > 1e-9 * std::max(scale, 1.0))
    throw std::invalid_argument("the grid is not mirror-symmetric in y (centroids differ by " +
                                std::to_string(worst) + ")");
  return m;
}

namespace {

// The interior state as one vector (k, j, i order, 5 per cell) and back.
void gather(const FlowSolver& s, std::vector<double>& v) {
  const Grid& g = s.grid();
  v.resize(static_cast<size_t>(5 * g.cells()));
  size_t n = 0;
  for (int k = 0; k < g.nk(); ++k)
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i)
        for (int c = 0; c < 5; ++c) v[n++] = s.q(i, j, k)[c];
}

void add_to_field(FlowSolver& s, const double* d, double scale) {
  const Grid& g = s.grid();
  size_t n = 0;
  for (int k = 0; k < g.nk(); ++k)
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < g.ni(); ++i)
        for (int c = 0; c < 5; ++c) s.q(i, j, k)[c] += scale * d[n++];
}

// v <- (v + sign M v) / 2 with M the mirror (y momentum flipped): sign -1 keeps the
// antisymmetric part, +1 the symmetric part.
void project(const Grid& g, const std::vector<int>& mirror, double sign, double* v) {
  const long ni = g.ni();
  std::vector<double> out(static_cast<size_t>(5 * g.cells()));
  for (long k = 0; k < g.nk(); ++k)
    for (long j = 0; j < g.nj(); ++j)
      for (long i = 0; i < ni; ++i) {
        const long a = 5 * ((k * g.nj() + j) * ni + i);
        const long b = 5 * ((k * g.nj() + j) * ni + mirror[static_cast<size_t>(i)]);
        for (int c = 0; c < 5; ++c) {
          const double mv = (c == 2 ? -1.0 : 1.0) * v[b + c];
          out[static_cast<size_t>(a + c)] = 0.5 * (v[a + c] + sign * mv);
        }
      }
  std::copy(out.begin(), out.end(), v);
}

double rms(const double* v, size_t n) {
  double s = 0.0;
  for (size_t i = 0; i < n; ++i) s += v[i] * v[i];
  return std::sqrt(s / static_cast<double>(n));
}

}  // namespace

FlowStability flow_stability(FlowSolver& solver, const RollState& frame,
                             const FlowStabilityOptions& o,
                             const std::function<void(int)>& progress) {
  o.validate();
  if (o.modes < 1) throw std::invalid_argument("flow_stability: no modes asked for");
  const Grid& g = solver.grid();
  const std::vector<int> mirror = mirror_cells(g);
  const size_t n = static_cast<size_t>(5 * g.cells());
  const FlowSolver::Snapshot base = solver.snapshot();
  std::vector<double> q0;
  gather(solver, q0);
  const int steps = o.steps();
  const double dt = o.horizon / steps;
  const double sign = o.symmetry == ModeSymmetry::antisymmetric ? -1.0 : 1.0;
  auto march_from = [&](const double* d, double scale, std::vector<double>& out) {
    solver.restore(base);
    solver.reset_time_history();
    if (d) add_to_field(solver, d, scale);
    for (int s = 0; s < steps; ++s) solver.unsteady_step(dt, frame);
    gather(solver, out);
  };
  FlowStability r;
  r.steps_per_operation = steps;
  std::vector<double> ref, moved;
  try {
    march_from(nullptr, 0.0, ref);
    {
      std::vector<double> drift(n);
      for (size_t i = 0; i < n; ++i) drift[i] = ref[i] - q0[i];
      r.base_drift = rms(drift.data(), n);
    }
    int count = 0;
    std::vector<double> x(n);
    const std::function<void(const double*, double*)> apply = [&](const double* xin, double* y) {
      std::copy(xin, xin + n, x.begin());
      if (o.symmetry != ModeSymmetry::all) project(g, mirror, sign, x.data());
      const double size = rms(x.data(), n);
      if (size == 0.0) {
        std::fill(y, y + n, 0.0);
        return;
      }
      const double scale = o.epsilon / size;
      march_from(x.data(), scale, moved);
      for (size_t i = 0; i < n; ++i) y[i] = (moved[i] - ref[i]) / scale;
      if (o.symmetry != ModeSymmetry::all) project(g, mirror, sign, y);
      if (progress) progress(++count);
    };
    // The first Krylov vector: the solver's antisymmetric seed's pattern (smooth, in
    // the wanted subspace), plus a little of every cell so that no mode is missed.
    std::vector<double> start(n);
    {
      const FlowSolver::Snapshot keep = solver.snapshot();
      solver.restore(base);
      solver.perturb_antisymmetric(1e-3);
      std::vector<double> seeded;
      gather(solver, seeded);
      solver.restore(keep);
      unsigned long h = 12345;
      for (size_t i = 0; i < n; ++i) {
        h = h * 6364136223846793005UL + 1442695040888963407UL;
        const double noise = static_cast<double>((h >> 33) & 0xFFFF) / 65535.0 - 0.5;
        start[i] = (seeded[i] - q0[i]) * 1e3 + 1e-3 * noise;
      }
      if (o.symmetry != ModeSymmetry::all) project(g, mirror, sign, start.data());
    }
    ArnoldiOptions ao;
    ao.eigenvalues = o.modes;
    ao.krylov = std::min<int>(o.krylov_size(), static_cast<int>(n));
    ao.max_restarts = o.max_restarts;
    ao.tolerance = o.tolerance;
    const ArnoldiResult a = leading_eigenpairs(static_cast<int>(n), apply, ao, start);
    r.operations = a.operations;
    r.restarts = a.restarts;
    r.converged = a.converged;
    for (size_t m = 0; m < a.values.size(); ++m) {
      const std::complex<double> mu = a.values[m];
      // A conjugate pair appears twice: keep the member of positive frequency.
      if (mu.imag() < 0.0) continue;
      FlowEigenmode e;
      e.multiplier = mu;
      const std::complex<double> lambda = std::log(mu) / o.horizon;
      e.growth_rate = lambda.real();
      e.frequency = std::abs(lambda.imag());
      e.residual = a.residuals[m] / std::max(std::abs(mu), 1e-300);
      std::vector<double> re(n);
      for (size_t i = 0; i < n; ++i) re[i] = a.vectors[m][i].real();
      if (mu.imag() != 0.0) {
        // The phase that makes the real part largest, so that the shape is not a node.
        double best = -1.0, bestphase = 0.0;
        for (int p = 0; p < 16; ++p) {
          const std::complex<double> rot = std::polar(1.0, kPi * p / 16.0);
          double s = 0.0;
          for (size_t i = 0; i < n; ++i) s += std::pow((rot * a.vectors[m][i]).real(), 2);
          if (s > best) best = s, bestphase = kPi * p / 16.0;
        }
        const std::complex<double> rot = std::polar(1.0, bestphase);
        for (size_t i = 0; i < n; ++i) re[i] = (rot * a.vectors[m][i]).real();
      }
      {
        std::vector<double> anti = re;
        project(g, mirror, -1.0, anti.data());
        const double all = rms(re.data(), n);
        e.antisymmetry = all > 0.0 ? std::pow(rms(anti.data(), n) / all, 2) : 0.0;
      }
      const double size = rms(re.data(), n);
      e.shape.resize(static_cast<size_t>(g.cells()));
      for (size_t c = 0; c < e.shape.size(); ++c)
        for (int v = 0; v < 5; ++v)
          e.shape[c][v] = size > 0.0 ? re[5 * c + static_cast<size_t>(v)] / size : 0.0;
      r.modes.push_back(std::move(e));
    }
  } catch (...) {
    solver.restore(base);
    throw;
  }
  solver.restore(base);
  std::stable_sort(
      r.modes.begin(), r.modes.end(),
      [](const FlowEigenmode& a, const FlowEigenmode& b) { return a.growth_rate > b.growth_rate; });
  return r;
}

}  // namespace wr

#pragma GCC diagnostic pop
