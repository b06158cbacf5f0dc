#include "core/io/output.hpp"

#include <fcntl.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace wr::io {

void write_atomic(const std::filesystem::path& path, const std::string& content) {
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(path.string(), std::string("cannot write: ") + std::strerror(errno));
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(tmp.c_str());  // nothing half-written is left
      throw FileError(path.string(), std::string("write failed: ") + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  // On disk before the rename: a crash leaves the old file or the new, whole.
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw FileError(path.string(), std::string("write failed: ") + std::strerror(err));
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw FileError(path.string(), std::string("write failed: ") + std::strerror(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw FileError(path.string(), std::string("cannot rename its temporary file into place: ") + std::strerror(err));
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
CellFields fields(const FlowSolver& s, const RollState& rs, int i, int j, int k) {
  const double g = s.flow().gamma;
  const State& q = s.q(i, j, k);
  CellFields f;
  f.rho = q[0];
  f.u = gas::velocity(q);
  f.p = gas::pressure(q, g);
  f.cp = (f.p - s.flow().p_inf()) / s.flow().q_inf();
  f.mach = f.u.norm() / std::sqrt(g * f.p / f.rho);
  f.urel = f.u - rs.omega().cross(s.grid().centroid(i, j, k));
  return f;
}
}  // namespace

namespace {
// A VTK structured grid of the points of layers k0 .. k1 (seam closed by repeating
// i = 0) and the cell data of cells k0 .. k1 - 1 (k1 = k0 + 1 and one point layer
// for a crossflow plane: its points at the layer's first station).
std::string vtk_structured(const FlowSolver& s, const RollState& rs, int k0, int k1, bool plane,
                           const std::string& title) {
  const Grid& g = s.grid();
  const int ni = g.ni(), nj = g.nj();
  const int kp1 = plane ? k0 : k1;  // last point layer
  const int ncell_k = plane ? 1 : k1 - k0;
  std::ostringstream os;
  os.precision(9);
  os << "# vtk DataFile Version 3.0\n" << title << "\nASCII\nDATASET STRUCTURED_GRID\n";
  os << "DIMENSIONS " << ni + 1 << ' ' << nj + 1 << ' ' << (plane ? 1 : kp1 - k0 + 1) << "\nPOINTS "
     << static_cast<long>(ni + 1) * (nj + 1) * (kp1 - k0 + 1) << " double\n";
  for (int k = k0; k <= kp1; ++k)
    for (int j = 0; j <= nj; ++j)
      for (int i = 0; i <= ni; ++i) {
        const Vec3& p = g.point(i, j, k);
        os << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
      }
  const long nc = static_cast<long>(ni) * nj * ncell_k;
  os << "CELL_DATA " << nc << '\n';
  auto each = [&](auto put) {
    for (int k = k0; k < k0 + ncell_k; ++k)
      for (int j = 0; j < nj; ++j)
        for (int i = 0; i < ni; ++i) put(fields(s, rs, i, j, k));
  };
  auto scalar = [&](const char* name, auto get) {
    os << "SCALARS " << name << " double 1\nLOOKUP_TABLE default\n";
    each([&](const CellFields& f) { os << get(f) << '\n'; });
  };
  scalar("density", [](const CellFields& f) { return f.rho; });
  scalar("pressure", [](const CellFields& f) { return f.p; });
  scalar("Cp", [](const CellFields& f) { return f.cp; });
  scalar("Mach", [](const CellFields& f) { return f.mach; });
  os << "VECTORS velocity double\n";
  each([&](const CellFields& f) { os << f.u.x() << ' ' << f.u.y() << ' ' << f.u.z() << '\n'; });
  os << "VECTORS velocity_relative double\n";
  each([&](const CellFields& f) { os << f.urel.x() << ' ' << f.urel.y() << ' ' << f.urel.z() << '\n'; });
  os << "VECTORS crossflow_velocity_relative double\n";
  each([&](const CellFields& f) { os << 0.0 << ' ' << f.urel.y() << ' ' << f.urel.z() << '\n'; });
  return os.str();
}
}  // namespace

std::string vtk_crossflow(const FlowSolver& s, const RollState& rs, int k) {
  std::ostringstream title;
  title << "wingrock crossflow plane x = " << s.grid().centroid(0, 0, k).x();
  return vtk_structured(s, rs, k, k + 1, true, title.str());
}

std::string vtk_field(const FlowSolver& s, const RollState& rs) {
  return vtk_structured(s, rs, 0, s.grid().nk(), false, "wingrock 3-D field");
}

std::string pvd(const std::vector<std::pair<double, std::string>>& files) {
  std::ostringstream os;
  os.precision(10);
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& [t, f] : files) os << "    <DataSet timestep=\"" << t << "\" file=\"" << f << "\"/>\n";
  os << "  </Collection>\n</VTKFile>\n";
  return os.str();
}

std::string crossflow_table(const FlowSolver& s, const RollState& rs, int k) {
  const Grid& g = s.grid();
  std::ostringstream os;
  os.precision(7);
  for (int i = 0; i <= g.ni(); ++i) {
    const int ii = g.wrap(i);
    for (int j = 0; j < g.nj(); ++j) {
      const Vec3& c = g.centroid(ii, j, k);
      const CellFields f = fields(s, rs, ii, j, k);
      // The conical crossflow velocity, relative to the rays from the apex:
      // v - (y/x) u, w - (z/x) u (in 3-D too, at stations on the wing, x > 0), so
      // that the vortices' swirl is not swamped by the free stream's crossflow.
      const double vc = f.urel.y() - c.y() / c.x() * f.urel.x();
      const double wc = f.urel.z() - c.z() / c.x() * f.urel.x();
      os << c.y() / c.x() << ' ' << c.z() / c.x() << ' ' << f.cp << ' ' << vc << ' ' << wc << '\n';
    }
    os << '\n';
  }
  return os.str();
}

}  // namespace wr::io

namespace wr::io {

std::string mode_crossflow_table(const FlowSolver& s, const std::vector<State>& shape, int k) {
  const Grid& g = s.grid();
  const double gam = s.flow().gamma, q = s.flow().q_inf();
  std::ostringstream os;
  os.precision(7);
  for (int i = 0; i <= g.ni(); ++i) {
    const int ii = g.wrap(i);
    for (int j = 0; j < g.nj(); ++j) {
      const Vec3& c = g.centroid(ii, j, k);
      const State& q0 = s.q(ii, j, k);
      const State& d = shape[static_cast<size_t>((static_cast<long>(k) * g.nj() + j) * g.ni() + ii)];
      // The linearised primitive perturbation: du = (dm - u drho) / rho,
      // dp = (gamma - 1) (dE - u . dm + |u|^2 / 2 drho).
      const double rho = q0[0];
      const Vec3 u(q0[1] / rho, q0[2] / rho, q0[3] / rho), dm(d[1], d[2], d[3]);
      const Vec3 du = (dm - u * d[0]) / rho;
      const double dp = (gam - 1.0) * (d[4] - u.dot(dm) + 0.5 * u.squaredNorm() * d[0]);
      os << c.y() / c.x() << ' ' << c.z() / c.x() << ' ' << dp / q << ' ' << du.y() << ' ' << du.z() << '\n';
    }
    os << '\n';
  }
  return os.str();
}

}  // namespace wr::io
