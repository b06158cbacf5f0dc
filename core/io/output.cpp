#include "core/io/output.hpp"

#include <fstream>
#include <sstream>
#include <unistd.h>

namespace wr::io {

void write_atomic(const std::filesystem::path& path, const std::string& content) {
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << content;
    out.flush();
    if (!out) throw std::runtime_error("write failed: " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  }
}

std::string surface_cp_csv(const std::vector<WallPoint>& points) {
  std::ostringstream os;
  os.precision(10);
  os << "i,y_over_x,z_over_x,Cp\n";
  for (size_t i = 0; i < points.size(); ++i)
    os << i << ',' << points[i].y << ',' << points[i].z << ',' << points[i].cp << '\n';
  return os.str();
}

namespace {
struct CellFields {
  double rho, p, cp, mach;
  Vec3 u, urel;
};
CellFields fields(const FlowSolver& s, const RollState& rs, int i, int j) {
  const double g = s.flow().gamma;
  const State& q = s.q(i, j, 0);
  CellFields f;
  f.rho = q[0];
  f.u = gas::velocity(q);
  f.p = gas::pressure(q, g);
  f.cp = (f.p - s.flow().p_inf()) / s.flow().q_inf();
  f.mach = f.u.norm() / std::sqrt(g * f.p / f.rho);
  f.urel = f.u - rs.omega().cross(s.grid().centroid(i, j, 0));
  return f;
}
}  // namespace

std::string vtk_crossflow(const FlowSolver& s, const RollState& rs) {
  const Grid& g = s.grid();
  const int ni = g.ni(), nj = g.nj();
  std::ostringstream os;
  os.precision(9);
  os << "# vtk DataFile Version 3.0\nwingrock crossflow plane x = 1\nASCII\nDATASET STRUCTURED_GRID\n";
  os << "DIMENSIONS " << ni + 1 << ' ' << nj + 1 << " 1\nPOINTS " << (ni + 1) * (nj + 1) << " double\n";
  for (int j = 0; j <= nj; ++j)
    for (int i = 0; i <= ni; ++i) {
      const Vec3& p = g.point(i, j, 0);
      os << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
  const long nc = static_cast<long>(ni) * nj;
  os << "CELL_DATA " << nc << '\n';
  auto scalar = [&](const char* name, auto get) {
    os << "SCALARS " << name << " double 1\nLOOKUP_TABLE default\n";
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) os << get(fields(s, rs, i, j)) << '\n';
  };
  scalar("density", [](const CellFields& f) { return f.rho; });
  scalar("pressure", [](const CellFields& f) { return f.p; });
  scalar("Cp", [](const CellFields& f) { return f.cp; });
  scalar("Mach", [](const CellFields& f) { return f.mach; });
  os << "VECTORS velocity double\n";
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const Vec3 u = fields(s, rs, i, j).u;
      os << u.x() << ' ' << u.y() << ' ' << u.z() << '\n';
    }
  os << "VECTORS crossflow_velocity_relative double\n";
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const Vec3 u = fields(s, rs, i, j).urel;
      os << 0.0 << ' ' << u.y() << ' ' << u.z() << '\n';
    }
  return os.str();
}

std::string crossflow_table(const FlowSolver& s, const RollState& rs) {
  const Grid& g = s.grid();
  std::ostringstream os;
  os.precision(7);
  for (int i = 0; i <= g.ni(); ++i) {
    const int ii = g.wrap(i);
    for (int j = 0; j < g.nj(); ++j) {
      const Vec3& c = g.centroid(ii, j, 0);
      const CellFields f = fields(s, rs, ii, j);
      // Conical crossflow velocity: v - (y/x) u, w - (z/x) u (relative to the rays).
      const double vc = f.urel.y() - c.y() / c.x() * f.urel.x();
      const double wc = f.urel.z() - c.z() / c.x() * f.urel.x();
      os << c.y() / c.x() << ' ' << c.z() / c.x() << ' ' << f.cp << ' ' << vc << ' ' << wc << '\n';
    }
    os << '\n';
  }
  return os.str();
}

}  // namespace wr::io
