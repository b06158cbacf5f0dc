#include "core/dynamics/flow_mode.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <complex>

namespace wr {

FlowMode analyse_flow_mode(const std::vector<double>& t, const std::vector<double>& x, double t_start, int stride) {
  FlowMode m;
  if (t.size() < 10 || x.size() != t.size()) return m;
  std::vector<double> y;
  size_t first = 0;
  while (first < t.size() && t[first] < t_start) ++first;
  const size_t n_all = t.size() - first;
  if (n_all < 10) return m;
  const int s = stride > 0 ? stride : std::max(1, static_cast<int>(n_all / 200));
  for (size_t i = first; i < t.size(); i += static_cast<size_t>(s)) y.push_back(x[i]);
  const double h = s * (t[1] - t[0]);
  const int n = static_cast<int>(y.size());
  if (n < 8) return m;
  Eigen::MatrixXd A(n - 2, 3);
  Eigen::VectorXd b(n - 2);
  for (int k = 2; k < n; ++k) {
    A(k - 2, 0) = y[k - 1];
    A(k - 2, 1) = y[k - 2];
    A(k - 2, 2) = 1.0;
    b(k - 2) = y[k];
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  const Eigen::VectorXd r = A * c - b;
  const double mean = b.mean();
  const double spread = std::sqrt((b.array() - mean).square().mean());
  m.fit_rms = spread > 0.0 ? std::sqrt(r.squaredNorm() / (n - 2)) / spread : 0.0;
  m.samples = n;
  const double a1 = c[0], a2 = c[1];
  const double disc = a1 * a1 + 4.0 * a2;
  if (disc < 0.0) {
    const std::complex<double> z(0.5 * a1, 0.5 * std::sqrt(-disc));
    m.oscillatory = true;
    m.growth_rate = std::log(std::abs(z)) / h;
    m.frequency = std::arg(z) / h;
  } else {
    const double z1 = 0.5 * (a1 + std::sqrt(disc)), z2 = 0.5 * (a1 - std::sqrt(disc));
    const double slow = std::max(std::abs(z1), std::abs(z2));
    if (!(slow > 0.0)) return m;
    m.growth_rate = std::log(slow) / h;
  }
  m.ok = std::isfinite(m.growth_rate);
  return m;
}

}  // namespace wr
