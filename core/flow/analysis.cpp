#include "core/flow/analysis.hpp"

#include <algorithm>
#include <cmath>

namespace wr::analysis {

double conical_shock_angle(const FlowSolver& s, int k) {
  const Grid& g = s.grid();
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < g.ni(); ++i) {
    // Steepest pressure fall with ray angle between neighbouring cells; a parabola
    // through the three gradients around it places the shock between cell centres.
    auto angle = [&](int j) {
      const Vec3& c = g.centroid(i, j, k);
      return std::atan2(std::hypot(c.y(), c.z()), c.x());
    };
    auto grad = [&](int j) {  // between cells j-1 and j
      return (s.pressure(i, j - 1, k) - s.pressure(i, j, k)) / (angle(j) - angle(j - 1));
    };
    int best = -1;
    double gmax = 0.0;
    for (int j = 1; j < g.nj(); ++j)
      if (grad(j) > gmax) {
        gmax = grad(j);
        best = j;
      }
    if (best < 0) continue;
    double a = 0.5 * (angle(best) + angle(best - 1));
    if (best > 1 && best + 1 < g.nj()) {
      const double gm = grad(best - 1), g0 = grad(best), gp = grad(best + 1);
      const double den = gm - 2.0 * g0 + gp;
      if (den < 0.0) {
        const double off = std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5);
        const double am = 0.5 * (angle(best - 1) + angle(best - 2));
        const double ap = 0.5 * (angle(best + 1) + angle(best));
        a += off > 0 ? off * (ap - a) : -off * (am - a);
      }
    }
    sum += a;
    ++n;
  }
  return n > 0 ? sum / n : std::nan("");
}

double mean_surface_cp(const FlowSolver& s, int k) {
  const auto pts = s.surface_cp(k);
  double sum = 0.0;
  for (const auto& p : pts) sum += p.cp;
  return sum / static_cast<double>(pts.size());
}

double wall_asymmetry(const FlowSolver& s) {
  double worst = 0.0;
  for (int k = 0; k < s.grid().nk(); ++k) {
    if (s.grid().inner(k) != InnerBoundary::wall) continue;
    const auto pts = s.surface_cp(k);
    const int ni = static_cast<int>(pts.size());
    // Face i spans points i..i+1 at phi = -2 pi i / ni; its mirror (y -> -y) is face ni/2 - 1 - i.
    for (int i = 0; i < ni; ++i) {
      const int m = s.grid().mirror_i(i);
      worst = std::max(worst, std::abs(pts[i].cp - pts[m].cp));
    }
  }
  return worst;
}

double outer_pressure_deviation(const FlowSolver& solver) {
  const Grid& g = solver.grid();
  const double pinf = solver.flow().p_inf(), q = solver.flow().q_inf();
  double worst = 0.0;
  for (int k = 0; k < g.nk(); ++k)
    for (int i = 0; i < g.ni(); ++i)
      worst = std::max(worst, std::abs(solver.pressure(i, g.nj() - 1, k) - pinf) / q);
  return worst;
}

VortexPair vortex_cores(const FlowSolver& s, int k) {
  const Grid& g = s.grid();
  const double pinf = s.flow().p_inf(), q = s.flow().q_inf();
  VortexPair v;
  v.left.cp = v.right.cp = 1e300;
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) {
      const Vec3& c = g.centroid(i, j, k);
      if (c.z() <= 0.0) continue;
      const double cp = (s.pressure(i, j, k) - pinf) / q;
      VortexCore& side = c.y() < 0.0 ? v.left : v.right;
      if (cp < side.cp) side = {cp, c.y() / c.x(), c.z() / c.x()};
    }
  return v;
}

double field_asymmetry(const FlowSolver& s) {
  const Grid& g = s.grid();
  const int ni = g.ni();
  const State qinf = s.flow().state(0.0);
  double odd = 0.0, all = 0.0;
  for (int k = 0; k < g.nk(); ++k)
    for (int j = 0; j < g.nj(); ++j)
      for (int i = 0; i < ni; ++i) {
        const int m = s.grid().mirror_i(i);
        State mq = s.q(m, j, k);
        mq[2] = -mq[2];
        odd += (0.5 * (s.q(i, j, k) - mq)).squaredNorm();
        all += (s.q(i, j, k) - qinf).squaredNorm();
      }
  return all > 0.0 ? std::sqrt(odd / all) : 0.0;
}

}  // namespace wr::analysis
