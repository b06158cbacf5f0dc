#include "core/grid/swept_volumes.hpp"

#include <stdexcept>

namespace wr {

void swept_volumes(const Grid& g, const std::vector<Vec3>& before, const std::vector<Vec3>& after, SweptVolumes& s) {
  if (before.size() != g.points().size() || after.size() != g.points().size())
    throw std::invalid_argument("swept_volumes: point sets do not fit the grid");
  const int ni = g.ni(), nj = g.nj(), nk = g.nk();
  auto b = [&](int i, int j, int k) -> const Vec3& { return before[static_cast<size_t>(g.point_index(i, j, k))]; };
  auto a = [&](int i, int j, int k) -> const Vec3& { return after[static_cast<size_t>(g.point_index(i, j, k))]; };
  s.i.assign(static_cast<size_t>(ni) * nj * nk, 0.0);
  s.j.assign(static_cast<size_t>(ni) * (nj + 1) * nk, 0.0);
  s.k.assign(static_cast<size_t>(ni) * nj * (nk + 1), 0.0);
  // Corner order c[t + 2 u + 4 v]: t = time (before, after), (u, v) the face's
  // in-plane offsets in the cyclic order that makes (t, u, v) right-handed.
  for (int k = 0; k < nk; ++k)
#pragma omp parallel for schedule(static)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        Vec3 c[8];
        for (int u = 0; u < 2; ++u)
          for (int v = 0; v < 2; ++v) {
            c[0 + 2 * u + 4 * v] = b(i, j + u, k + v);
            c[1 + 2 * u + 4 * v] = a(i, j + u, k + v);
          }
        s.i[i + static_cast<size_t>(ni) * (j + static_cast<size_t>(nj) * k)] = hex_volume(c);
      }
  const int njp = nj + 1;
  for (int k = 0; k < nk; ++k)
#pragma omp parallel for schedule(static)
    for (int j = 0; j < njp; ++j)
      for (int i = 0; i < ni; ++i) {
        Vec3 c[8];
        for (int u = 0; u < 2; ++u)
          for (int v = 0; v < 2; ++v) {
            c[0 + 2 * u + 4 * v] = b(i + v, j, k + u);
            c[1 + 2 * u + 4 * v] = a(i + v, j, k + u);
          }
        s.j[i + static_cast<size_t>(ni) * (j + static_cast<size_t>(nj + 1) * k)] = hex_volume(c);
      }
  // A k face whose corners keep their x (a conical section deforming in its own
  // plane) sweeps no volume: exactly zero, not a round-off residue.
  for (int k = 0; k <= nk; ++k)
#pragma omp parallel for schedule(static)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        Vec3 c[8];
        bool in_plane = true;
        for (int u = 0; u < 2; ++u)
          for (int v = 0; v < 2; ++v) {
            c[0 + 2 * u + 4 * v] = b(i + u, j + v, k);
            c[1 + 2 * u + 4 * v] = a(i + u, j + v, k);
            in_plane = in_plane && c[0 + 2 * u + 4 * v].x() == c[1 + 2 * u + 4 * v].x() &&
                       c[0 + 2 * u + 4 * v].x() == c[0].x();
          }
        s.k[i + static_cast<size_t>(ni) * (j + static_cast<size_t>(nj) * k)] = in_plane ? 0.0 : hex_volume(c);
      }
}


SweptVolumes swept_volumes(const Grid& before, const Grid& after) {
  SweptVolumes s;
  swept_volumes(after, before.points(), after.points(), s);
  return s;
}

}  // namespace wr
