// The residual of the central scheme (solver.scheme "central"): central fluxes
// plus Jameson-type 2nd/4th-difference dissipation with a pressure sensor, the
// spectral radii scaled by direction (Martinelli), the dissipated vector
// [rho, rho u, rho H] (total enthalpy stays uniform).  The common parts (wall,
// conical faces, frame source) are Residual's.
//
// Layout: the face loops work on structure-of-arrays planes of the padded field
// (the state, rho H, pressure, velocity, sensors: Residual::cell_terms fills them)
// and of the faces (area vectors, grid fluxes), a row of faces at a time with i
// innermost, so that every stencil access is a contiguous load at a fixed offset
// and the face loop vectorises; the sums are accumulated in planes per component
// and written to the cell-ordered residual once.  The same sums in the same order
// as face-by-face evaluation.
#pragma once

#include <array>

#include "core/flow/line_vector.hpp"
#include "core/flow/residual.hpp"

namespace wr {

class CentralResidual : public Residual {
 public:
  CentralResidual(const FlowField& layout, const SolverOptions& options, double gamma);
  void evaluate(const Grid& grid, const FlowField& field, const GridFluxes& gf, const Vec3& omega,
                std::vector<State>& R) override;

 private:
  /// A direction's faces as planes: area vector, moment, grid flux (per evaluate).
  struct FacePlanes {
    std::vector<double> sx, sy, sz, mx, my, mz, sg;
    void resize(size_t n);
  };
  /// Per thread: one row's face dissipation coefficient and fluxes (on lines of their
  /// own: the threads write them every row).
  struct Row {
    LineVector<double> lamf, f0, f1, f2, f3, f4;
  };
  void cache_faces(const Grid& grid);

  FacePlanes fi_, fj_, fk_;  // i faces (cidx), j faces (ni (nj + 1) per layer), k faces
  long faces_revision_ = -1;
  std::vector<double> nu_i_, nu_j_, nu_k_;  // padded: the pressure sensor per direction
  std::array<std::vector<double>, 5> rs_;   // interior: the residual by component
  std::array<std::vector<double>, 5> fs_;   // conical: the j faces' fluxes by component
  std::vector<Row> rows_;
};

}  // namespace wr
