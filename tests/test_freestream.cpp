// Free-stream preservation on the delta-wing grid with the wall replaced by far
// field: the discrete geometric conservation law of the rolling frame.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/helpers.hpp"

namespace wr {
namespace {

// The residual of a uniform free stream is only the frame term V rho omega x u:
// the body-axis components of the free stream turn at -omega x u.  Everything
// else (the face fluxes and grid fluxes of the moving frame) must cancel.
double max_relative_residual(FlowSolver& s, const RollState& rs) {
  std::vector<State> R(s.grid().cells());
  s.residual(rs, R);
  const State qf = s.flow().state(rs.theta);
  for (int j = 0; j < s.grid().nj(); ++j)
    for (int i = 0; i < s.grid().ni(); ++i)
      R[i + s.grid().ni() * j].segment<3>(1) -=
          s.grid().volume(i, j, 0) * rs.omega().cross(Vec3(qf.segment<3>(1)));
  const State q = s.flow().state(rs.theta);
  double worst = 0.0;
  const Grid& g = s.grid();
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i) {
      // Scale: the largest single face flux of the cell.
      const double scale = q.norm() * s.flow().mach * g.face_k(i, j, 0).norm();
      worst = std::max(worst, R[i + g.ni() * j].norm() / scale);
    }
  return worst;
}

class FreeStream : public ::testing::Test {
 protected:
  Grid grid = Grid::conical(testing::delta(), testing::grid(48, 40, 1.5));
};

TEST_F(FreeStream, ResidualVanishesAtRestInRollAndInForcedRoll) {
  SolverOptions o;
  o.far_field_wall = true;
  for (const FluxScheme scheme : {FluxScheme::central, FluxScheme::upwind}) {
  o.scheme = scheme;
  FlowSolver s(grid, testing::flow(1.4, 35.0), o);
  for (RollState rs : {RollState{0.0, 0.0}, RollState{0.3, 0.0}, RollState{0.0, 0.8},
                       RollState{deg2rad(-12.0), -1.7}}) {
    s.set_uniform(s.flow().state(rs.theta));
    EXPECT_LT(max_relative_residual(s, rs), 1e-12)
        << "scheme " << static_cast<int>(scheme) << " theta " << rs.theta << " rate " << rs.rate;
  }
  }
}

// Advanced in time (wall replaced by far field), a uniform flow turns with the
// rotating free stream: the error of the body-axis state falls at the order of
// BDF2.  The far-field ghost state is the exact free stream while the interior
// carries the time-discretisation error, so the flow is uniform in space only
// to that error (not to round-off): the spread is bounded by it.
using testing::Method;
class RotatingFreeStream : public FreeStream, public ::testing::WithParamInterface<Method> {};

TEST_P(RotatingFreeStream, FollowsTheFreeStreamToSecondOrder) {
  const double T = 1.0, w = 2.0, A = deg2rad(20.0);
  auto motion = [&](double t) { return RollState{A * std::sin(w * t), A * w * std::cos(w * t)}; };
  std::vector<double> errors;
  for (int n : {10, 20, 40}) {
    SolverOptions o;
    o.far_field_wall = true;
    // The diagonal form's pseudo-time iteration converges more slowly on this
    // rotating flow (measured: with 20 subiterations the step is not converged and
    // the observed order falls to 1.2); 40 converge it.
    o.subiterations = GetParam().form == FactorizationKind::diagonal ? 40 : 20;
    o.scheme = GetParam().scheme;
    o.factorization = GetParam().form;
    FlowSolver s(grid, testing::flow(1.4, 35.0), o);
    s.set_uniform(s.flow().state(0.0));
    const double dt = T / n;
    for (int m = 1; m <= n; ++m) s.unsteady_step(dt, motion(m * dt));
    const State exact = s.flow().state(motion(T).theta);
    double err = 0.0, spread = 0.0;
    const State ref = s.q(grid.ni() / 4, grid.nj() / 2, 0);
    for (int j = 0; j < grid.nj(); ++j)
      for (int i = 0; i < grid.ni(); ++i) {
        err = std::max(err, (s.q(i, j, 0) - exact).norm());
        spread = std::max(spread, (s.q(i, j, 0) - ref).norm());
      }
    std::printf("n = %d: max error %.3e, spread %.3e\n", n, err, spread);
    EXPECT_LT(spread, 2.0 * err + 1e-12);
    errors.push_back(err);
  }
  const double p1 = std::log2(errors[0] / errors[1]), p2 = std::log2(errors[1] / errors[2]);
  std::printf("observed orders %.2f %.2f\n", p1, p2);
  EXPECT_GT(p2, 1.7);
  EXPECT_LT(p2, 2.5);
}

INSTANTIATE_TEST_SUITE_P(Schemes, RotatingFreeStream, testing::methods(), testing::method_name);

}  // namespace
}  // namespace wr
