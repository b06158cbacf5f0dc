// The steady flow's linear stability (core/flow/stability.hpp): Arnoldi recovers a
// known spectrum; the least-stable antisymmetric mode of a coarse conical flow
// agrees with the seeded march's relaxation; the march keeps the mirror symmetry,
// so that mirrored seeds give mirrored flows to round-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>

#include "core/coupling/simulation.hpp"
#include "core/flow/stability.hpp"

namespace wr {
namespace {

// A real operator with a known spectrum: 2x2 blocks [a -b; b a] (eigenvalues
// a +- ib) and a diagonal, mixed by an orthogonal similarity so that no basis
// vector is an eigenvector.
struct KnownOperator {
  int n = 120;
  Eigen::MatrixXd A;
  KnownOperator() {
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
    const double blocks[3][2] = {{0.9, 0.3}, {0.7, -0.5}, {0.5, 0.1}};
    for (int b = 0; b < 3; ++b) {
      D(2 * b, 2 * b) = D(2 * b + 1, 2 * b + 1) = blocks[b][0];
      D(2 * b, 2 * b + 1) = -blocks[b][1];
      D(2 * b + 1, 2 * b) = blocks[b][1];
    }
    D(6, 6) = -0.95;  // real, second largest in magnitude after the first pair
    for (int i = 7; i < n; ++i) D(i, i) = 0.4 * std::cos(0.37 * i);
    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    Eigen::MatrixXd M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = g(rng);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(M);
    const Eigen::MatrixXd Q = qr.householderQ();
    A = Q * D * Q.transpose();
  }
};

TEST(Stability, ArnoldiRecoversAKnownSpectrum) {
  const KnownOperator k;
  const std::function<void(const double*, double*)> apply = [&](const double* x, double* y) {
    Eigen::Map<Eigen::VectorXd>(y, k.n) = k.A * Eigen::Map<const Eigen::VectorXd>(x, k.n);
  };
  ArnoldiOptions o;
  o.eigenvalues = 5;
  o.krylov = 20;
  o.tolerance = 1e-12;
  const ArnoldiResult r = leading_eigenpairs(k.n, apply, o);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.values.size(), 5u);
  // By decreasing modulus: 0.95, 0.949 (the pair), 0.860 (the pair); then 0.51 and 0.4.
  const std::complex<double> want[5] = {
      {-0.95, 0.0}, {0.9, 0.3}, {0.9, -0.3}, {0.7, 0.5}, {0.7, -0.5}};
  for (const auto& w : want) {
    double best = 1e9;
    for (const auto& v : r.values) best = std::min(best, std::abs(v - w));
    EXPECT_LT(best, 1e-10) << w;
  }
  for (double res : r.residuals) EXPECT_LT(res, 1e-9);
  EXPECT_GT(r.operations, o.krylov - 1);
}

TEST(Stability, ArnoldiRefusesAKrylovSpaceTooSmall) {
  const std::function<void(const double*, double*)> id = [](const double* x, double* y) {
    std::copy(x, x + 10, y);
  };
  ArnoldiOptions o;
  o.eigenvalues = 4;
  o.krylov = 5;
  EXPECT_THROW(leading_eigenpairs(10, id, o), std::invalid_argument);
}

SimulationOptions coarse_steady(double alpha) {
  SimulationOptions o;
  o.grid.ni = 24;
  o.grid.nj = 24;
  o.flow.alpha_deg = alpha;
  o.solver.steady = true;
  o.solver.max_iters = 3000;
  o.solver.residual_drop = 9.0;
  o.reference.area = o.geometry.planform_area();
  return o;
}

TEST(Stability, TheGridsCellsAreMirrorImages) {
  const SimulationOptions o = coarse_steady(35.0);
  CoupledSimulation sim(o);
  const std::vector<int> m = mirror_cells(sim.grid());
  ASSERT_EQ(static_cast<int>(m.size()), sim.grid().ni());
  for (int i = 0; i < sim.grid().ni(); ++i)
    EXPECT_EQ(m[static_cast<size_t>(m[static_cast<size_t>(i)])], i);
}

// The least-stable antisymmetric mode against the seeded march's two-root Prony fit
// on the same grid: the same decay rate (the march's dt 0.01 against the map's 0.05,
// and the fit's window, allow a few per cent).
TEST(Stability, TheLeastStableModeMatchesTheSeededMarch) {
  SimulationOptions o = coarse_steady(35.0);
  o.stability.modes = 4;
  o.stability.dt = 0.05;
  CoupledSimulation steady(o);
  steady.start();
  const RunSummary s = steady.summary();
  ASSERT_TRUE(s.stability);
  ASSERT_TRUE(s.stability->converged);
  ASSERT_FALSE(s.stability->modes.empty());
  const FlowEigenmode& lead = s.stability->modes.front();
  EXPECT_LT(lead.residual, 1e-4);
  EXPECT_NEAR(lead.antisymmetry, 1.0, 1e-9);
  EXPECT_LT(lead.growth_rate, 0.0);  // the symmetric flow at 35 degrees is stable

  SimulationOptions m = coarse_steady(35.0);
  m.solver.steady = false;
  m.solver.subiterations = 4;
  m.march_seed = 1e-3;
  m.time.dt = 0.01;
  m.time.t_end = 8.0;
  CoupledSimulation march(m);
  ASSERT_EQ(march.run(), RunStatus::finished);
  const RunSummary r = march.summary();
  ASSERT_TRUE(r.flow_mode && r.flow_mode->ok);
  EXPECT_NEAR(r.flow_mode->growth_rate, lead.growth_rate, 0.05 * std::abs(lead.growth_rate));
}

// The symmetric subspace holds other modes: its least-stable one is not the
// antisymmetric one, and its shape is symmetric.
TEST(Stability, TheSymmetricSubspaceGivesSymmetricModes) {
  SimulationOptions o = coarse_steady(35.0);
  o.stability.modes = 2;
  o.stability.symmetry = ModeSymmetry::symmetric;
  CoupledSimulation sim(o);
  sim.start();
  const RunSummary s = sim.summary();
  ASSERT_TRUE(s.stability && !s.stability->modes.empty());
  EXPECT_LT(s.stability->modes.front().antisymmetry, 1e-9);
}

// Mirror-equivariance of the march: seeds of opposite sign give flows that are mirror
// images, C_r and C_Y of opposite sign and C_N equal, to round-off.
TEST(Stability, MirroredSeedsGiveMirroredFlows) {
  auto run = [](double seed) {
    SimulationOptions o = coarse_steady(45.0);
    o.solver.scheme = FluxScheme::upwind;
    o.solver.max_iters = 60;        // mid-way: the seed's moment has not yet decayed
    o.solver.residual_drop = 12.0;  // stops at max_iters
    o.perturbation = seed;
    CoupledSimulation sim(o);
    sim.start();
    return sim.summary();
  };
  const RunSummary a = run(0.01), b = run(-0.01);
  EXPECT_GT(std::abs(a.Cr), 1e-6);  // the seed has left a rolling moment to compare
  EXPECT_NEAR(a.Cr, -b.Cr, 1e-12);
  EXPECT_NEAR(a.CY, -b.CY, 1e-12);
  EXPECT_NEAR(a.CN, b.CN, 1e-12);
}

// The steady state is unique below alpha_c: reached by continuation from a lower
// incidence it is the state reached from the free stream.
TEST(Stability, AContinuationStartReachesTheSameSteadyState) {
  SimulationOptions direct = coarse_steady(38.0);
  SimulationOptions continued = coarse_steady(38.0);
  continued.continuation_alpha_deg = {34.0, 36.0};
  CoupledSimulation a(direct), b(continued);
  a.start();
  b.start();
  ASSERT_EQ(b.continuation().size(), 2u);
  EXPECT_GT(b.continuation().front().second.drop(), 8.9);
  const RunSummary ra = a.summary(), rb = b.summary();
  EXPECT_NEAR(ra.CN, rb.CN, 1e-7 * ra.CN);
  EXPECT_LT(rb.flow_asymmetry, 1e-9);
}

// Held symmetric past alpha_c, the steady iteration converges to the symmetric branch
// whose antisymmetric mode grows; its C_r is zero to round-off.
// (Not on the coarse grids: at 24 x 24 to 48 x 48 the symmetric branch is still
// stable at 44 degrees; on the paper's 64 x 64 alpha_c is 40.6, growth 0.227 at 42.)
TEST(Stability, TheSymmetricBranchPastAlphaCIsUnstable) {
  SimulationOptions o = coarse_steady(42.0);
  o.grid.ni = 64;
  o.grid.nj = 64;
  o.continuation_alpha_deg = {40.0};
  o.solver.impose_symmetry = true;
  o.solver.residual_drop = 7.0;
  o.stability.modes = 2;
  CoupledSimulation sim(o);
  sim.start();
  const RunSummary r = sim.summary();
  ASSERT_GT(*r.residual_drop, 6.9);
  EXPECT_LT(std::abs(r.Cr), 1e-14);
  ASSERT_TRUE(r.stability && !r.stability->modes.empty());
  EXPECT_GT(r.stability->modes.front().growth_rate, 0.0);
}

TEST(Stability, BadOptionsNameTheirKey) {
  SimulationOptions o = coarse_steady(35.0);
  o.stability.modes = 2;
  o.solver.steady = false;
  try {
    o.validate();
    FAIL() << "a time-accurate study with stability.modes was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "stability.modes");
  }
  o.solver.steady = true;
  o.stability.dt = 2.0;
  o.stability.horizon = 1.0;
  try {
    o.validate();
    FAIL() << "stability.dt > horizon was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "stability.dt");
  }
}

}  // namespace
}  // namespace wr
