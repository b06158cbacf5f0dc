// Structured hexahedral grids and their finite-volume metrics.
//
// Index directions: i wraps around the body (periodic, ni cells = ni points),
// j runs from the wall (j = 0 face) to the far field (j = nj face), k runs along
// the body axis x.  Points are stored for i in [0, ni) (the seam closes on
// itself), j in [0, nj], k in [0, nk].  The triple (i, j, k) is right-handed.
//
// Face area vectors point in the increasing-index direction; face moments are
// the exact integrals  m = int r x n dS  over the bilinear face, so that the
// grid flux of a rigid rotation omega is  omega . m  and the discrete geometric
// conservation law holds to round-off (the moments of a closed cell sum to 0).
#pragma once

#include <string>
#include <vector>

#include "core/types.hpp"

namespace wr {

enum class Body { delta, cone };

/// The delta wing's cross-section: the ellipse sharpened to a wedge edge (the paper's
/// section), or a flat plate of constant thickness whose edges are bevelled on both
/// sides over bevel_width of the semi-span.
enum class Section { sharpened_ellipse, bevelled_plate };

/// The flow model: one cell layer with conical similarity, or the full 3-D body.
enum class GridMode { conical, three_d };

/// The inner (j = 0) boundary of an axial cell layer of a 3-D grid: the wing's
/// wall; the axis upstream of the apex (a pole: the face has no area, and the
/// ghosts take the cells across it); the wake behind the trailing edge (a cut:
/// the slit's two sides exchange through their faces).  Conical grids: wall.
enum class InnerBoundary : unsigned char { wall, pole, cut };

/// Body section at the conical station x = 1.
struct GeometryOptions {
  Body body = Body::delta;
  double sweep_deg = 80.0;          // leading-edge sweep (delta)
  double thickness_ratio = 0.05;    // max thickness / span of the section (delta)
  Section section = Section::sharpened_ellipse;
  double bevel_width = 0.25;        // bevelled plate: the bevel's span / the semi-span
  double cone_half_angle_deg = 10;  // circular cone
  /// Throws InputError naming the key.
  void validate() const;
  double semi_span() const;        // at x = 1
  double planform_area() const;    // apex to x = 1 (delta); base-circle area (cone)
};

struct GridOptions {
  int ni = 64;                // points around (periodic)
  int nj = 64;                // points from wall to far field
  int nk = 2;                 // points along x (2 = conical: one cell layer)
  GridMode mode = GridMode::conical;
  double outer_radius = 1.5;  // far-field radius at x = 1 (units of x); 3-D: the domain radius
  // 3-D: the domain is a hemisphere of radius outer_radius centred at the trailing
  // edge, a cylinder behind it, the exit plane exit_distance behind the trailing
  // edge; of the nk - 1 axial cells, upstream_cells lie between the hemisphere's
  // nose and the apex, wake_cells behind the trailing edge, the rest on the wing.
  int upstream_cells = 4;
  int wake_cells = 7;
  double exit_distance = 2.0;
  double stretching = 3.5;    // exponential clustering toward the wall
  double axial_step = 0.01;   // conical layer: sections at x = 1 and 1 + axial_step
  // Points around the section: the density in the polar angle phi of the map is
  //   1 + leeward_clustering sin(phi) + edge_clustering cos(2 phi)
  // (phi = 0, pi the leading edges, pi / 2 the leeward centre line), so both 0 is
  // uniform in phi; each half of the section keeps its edge points (left-right
  // symmetric).  The sum must stay below 0.9 (the windward density above 0.1).
  double leeward_clustering = 0.0;
  double edge_clustering = 0.0;
  void validate() const;
};

/// The polar angles psi = -phi in [0, 2 pi) of the ni points around the section
/// (clockwise from the right leading edge), for the clustering of `options`.
std::vector<double> section_angles(const GridOptions& options);

class Grid {
 public:
  static constexpr double kMaxSkew = 0.995;  // about 5.7 degrees between index directions
  /// Conical O-grid (modified Joukowski map, see grid.cpp) with a single axial cell.
  static Grid conical(const GeometryOptions& geometry, const GridOptions& options);
  /// 3-D grid of crossflow O-grids (the same map at every axial station, see grid.cpp);
  /// refused (InputError, key "grid") when a cell folds or the worst skew exceeds kMaxSkew.
  static Grid three_d(const GeometryOptions& geometry, const GridOptions& options);
  /// The grid of options.mode.
  static Grid make(const GeometryOptions& geometry, const GridOptions& options);

  /// Builds metrics from points; throws std::runtime_error on a non-positive cell.
  /// `inner` gives the j = 0 boundary of each axial layer (empty: all wall).
  Grid(int ni, int nj, int nk, std::vector<Vec3> points, bool conical, std::vector<InnerBoundary> inner = {});

  /// Moves the points (same layout) and rebuilds every metric; throws
  /// std::runtime_error, leaving the grid unchanged, if a cell would fold.
  void move_points(std::vector<Vec3> points);
  const std::vector<Vec3>& points() const { return points_; }
  long point_index(int i, int j, int k) const { return pidx(wrap(i), j, k); }

  int ni() const { return ni_; }  // cells around
  /// Cell (or wall face) i's mirror image in y (y -> -y, same j and k): the grids are
  /// mirror-symmetric, point i at phi = -2 pi i / ni.
  int mirror_i(int i) const { return ((ni_ / 2 - 1 - i) % ni_ + ni_) % ni_; }
  int nj() const { return nj_; }  // cells normal
  int nk() const { return nk_; }  // cells axial
  long cells() const { return static_cast<long>(ni_) * nj_ * nk_; }
  bool is_conical() const { return conical_; }
  InnerBoundary inner(int k) const { return inner_[static_cast<size_t>(k)]; }
  /// The cell whose state the ghosts of (i, 0, k) take across a pole or a cut.
  int partner(int i, int k) const {
    return inner(k) == InnerBoundary::pole ? (i + ni_ / 2) % ni_ : ni_ - 1 - i;
  }

  const Vec3& point(int i, int j, int k) const { return points_[pidx(wrap(i), j, k)]; }
  const double& volume(int i, int j, int k) const { return vol_[cidx(i, j, k)]; }
  const Vec3& centroid(int i, int j, int k) const { return centre_[cidx(i, j, k)]; }
  // Face i (between cells i-1 and i), j face (between j-1 and j), k face.
  const Vec3& face_i(int i, int j, int k) const { return si_[cidx(wrap(i), j, k)]; }
  const Vec3& face_j(int i, int j, int k) const { return sj_[fj(i, j, k)]; }
  const Vec3& face_k(int i, int j, int k) const { return sk_[fk(i, j, k)]; }
  const Vec3& moment_i(int i, int j, int k) const { return mi_[cidx(wrap(i), j, k)]; }
  const Vec3& moment_j(int i, int j, int k) const { return mj_[fj(i, j, k)]; }
  const Vec3& moment_k(int i, int j, int k) const { return mk_[fk(i, j, k)]; }
  Vec3 face_centre_j(int i, int j, int k) const;

  /// An id of the metrics, new at every build (construction, move_points) and unique
  /// across grids; a copy keeps it.  Caches of derived metrics key on it.
  long revision() const { return revision_; }

  /// The axial cell layer whose wall face spans the station x (conical: 0; the
  /// nearest layer when x lies outside the wall).
  int layer_at(double x) const;

  /// Smallest cell volume over the largest (a grid-quality figure).
  double min_volume() const;
  /// Smallest cell volume (absolute).
  double smallest_volume() const;
  /// Worst skew: the largest |cos| of the angle between a cell's i and j (and k)
  /// directions, centre to face centre (0 orthogonal, 1 degenerate).
  double worst_skew() const;
  double axial_step() const { return conical_ ? point(0, 0, 1).x() - point(0, 0, 0).x() : 0.0; }

  /// i wrapped into [0, ni): for i in [-ni, 2 ni), as every stencil asks (no division).
  int wrap(int i) const { return i < 0 ? i + ni_ : i >= ni_ ? i - ni_ : i; }

 private:
  long pidx(int i, int j, int k) const { return i + static_cast<long>(ni_) * (j + (nj_ + 1L) * k); }
  long cidx(int i, int j, int k) const { return i + static_cast<long>(ni_) * (j + static_cast<long>(nj_) * k); }
  long fj(int i, int j, int k) const { return wrap(i) + static_cast<long>(ni_) * (j + (nj_ + 1L) * k); }
  long fk(int i, int j, int k) const { return wrap(i) + static_cast<long>(ni_) * (j + static_cast<long>(nj_) * k); }

  void build_metrics();

  int ni_, nj_, nk_;
  bool conical_;
  std::vector<InnerBoundary> inner_;
  long revision_ = 0;
  std::vector<Vec3> points_;
  std::vector<double> vol_;
  std::vector<Vec3> centre_, si_, sj_, sk_, mi_, mj_, mk_;
};

/// Volume of a hexahedron with bilinear faces from its 8 corners, ordered
/// (i, j, k) lexicographically: c[a + 2 b + 4 d] is the corner at offsets (a, b, d).
/// The same divergence-theorem formula as the grid's cell volumes, so swept
/// volumes of faces add up exactly to the cells' volume change.
double hex_volume(const Vec3 c[8]);

/// Area vector and moment  (int n dS, int r x n dS)  of the bilinear quad p0 p1 p2 p3
/// (cyclic order; normal by the right-hand rule).
void quad_metrics(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, Vec3& area,
                  Vec3& moment);

}  // namespace wr
