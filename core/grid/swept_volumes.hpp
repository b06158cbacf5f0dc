// Swept volumes of the faces of a moving grid: the volume each face sweeps
// between two positions of the grid's points, signed along the face's area
// vector.  They sum over each cell to its volume change exactly (the same
// divergence-theorem hexahedron volume as the cells'), which is what makes the
// grid fluxes of a deforming grid satisfy the geometric conservation law.
#pragma once

#include <vector>

#include "core/grid/grid.hpp"

namespace wr {

/// i faces [cells], j faces [ni * (nj+1) * nk], k faces [ni * nj * (nk+1)].
struct SweptVolumes {
  std::vector<double> i, j, k;
  bool empty() const { return i.empty() && j.empty() && k.empty(); }
  void clear() {  // keeps the capacity: the next fill allocates nothing
    i.clear();
    j.clear();
    k.clear();
  }
};

/// From the points `before` to `after`, both in `layout`'s point order; fills
/// `out` (reusing its storage).  Throws std::invalid_argument on a size mismatch.
void swept_volumes(const Grid& layout, const std::vector<Vec3>& before, const std::vector<Vec3>& after,
                   SweptVolumes& out);
/// The same between two grids of one layout.
SweptVolumes swept_volumes(const Grid& before, const Grid& after);

}  // namespace wr
