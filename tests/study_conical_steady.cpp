// The paper's conical case, steady: 80-degree delta, alpha 35, M 1.4.
// Symmetric or asymmetric?  C_N on three grids and the observed order.
// (Study label: run with ctest -L study; results in docs/validation.md.)
#include <gtest/gtest.h>

#include <cmath>

#include "core/theory/theory.hpp"
#include "tests/helpers.hpp"

namespace wr {
namespace {

struct Outcome {
  double cn, cr, drop, asym;
  int iters;
};

Outcome run(int n, double perturbation, int iters, double drop) {
  const auto geo = testing::delta();
  const Grid g = Grid::conical(geo, testing::grid(n, n, 1.5));
  SolverOptions o;
  o.max_iters = iters;
  o.residual_drop = drop;
  o.cfl_ramp = n > 64 ? 400 : 50;  // the finest grid needs a gentler impulsive start
  FlowSolver s(g, testing::flow(1.4, 35.0), o);
  if (perturbation != 0.0) s.perturb_antisymmetric(perturbation);
  const auto rep = s.solve_steady({});
  const Loads L = s.loads({}, ReferenceValues{geo.planform_area(), 1.0});
  return {L.CN, L.Cr, rep.drop(), analysis::wall_asymmetry(s), rep.iterations};
}

TEST(PaperConicalSteady, SymmetricStateAndGridConvergence) {
  std::vector<double> cn;
  for (int n : {32, 64, 128}) {
    const Outcome o = run(n, 0.0, 4000, 5.0);
    std::printf("grid %d x %d x 2: CN %.5f Cr %.3e drop %.2f iterations %d asym %.2e\n", n, n, o.cn, o.cr, o.drop,
                o.iters, o.asym);
    EXPECT_GT(o.drop, 4.9);
    cn.push_back(o.cn);
  }
  const double order = std::log2(std::abs(cn[0] - cn[1]) / std::abs(cn[1] - cn[2]));
  std::printf("observed order of C_N: %.2f, Richardson estimate %.5f\n", order,
              cn[2] + (cn[2] - cn[1]) / (std::pow(2.0, order) - 1.0));
  EXPECT_GT(order, 0.5);
  std::printf("Polhamus (full planform, slender constants): %.4f\n",
              theory::polhamus_normal_force(deg2rad(35.0), 4 * std::tan(deg2rad(10.0))));
}

TEST(PaperConicalSteady, AntisymmetricSeedGrowsOrDecays) {
  const Outcome base = run(64, 0.0, 6000, 12.0);
  const Outcome seeded = run(64, 1e-4, 6000, 12.0);
  std::printf("unseeded: CN %.5f Cr %.4e asym %.3e drop %.2f\n", base.cn, base.cr, base.asym, base.drop);
  std::printf("seeded 1e-4: CN %.5f Cr %.4e asym %.3e drop %.2f\n", seeded.cn, seeded.cr, seeded.asym, seeded.drop);
  // The measured behaviour (docs/validation.md section 6): in pseudo-time an
  // antisymmetric mode grows out of round-off or out of the seed; the iteration
  // wanders among asymmetric iterates with a small rolling moment and never reaches
  // 12 orders.  (In physical time the same disturbance decays.)
  for (const Outcome* o : {&base, &seeded}) {
    EXPECT_LT(o->drop, 12.0);
    EXPECT_GT(o->asym, 1e-3);
    EXPECT_LT(std::abs(o->cr), 0.01);
  }
}

}  // namespace
}  // namespace wr
