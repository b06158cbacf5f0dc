#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/flow/gas.hpp"

namespace wr {
namespace {

State sample_state() { return gas::conservative(1.3, Vec3(0.9, -0.4, 0.7), 0.8, 1.4); }

// p / rho^gamma of the sample state, and invariant under an isentropic compression
// (rho -> 2 rho, p -> 2^gamma p) at any velocity.
TEST(Gas, EntropyIsPOverRhoToTheGamma) {
  EXPECT_NEAR(gas::entropy(sample_state(), 1.4), 0.8 / std::pow(1.3, 1.4), 1e-14);
  const State squeezed = gas::conservative(2.6, Vec3(0.1, 0.2, 0.3), 0.8 * std::pow(2.0, 1.4), 1.4);
  EXPECT_NEAR(gas::entropy(squeezed, 1.4), gas::entropy(sample_state(), 1.4), 1e-14);
}

// Central finite differences of the flux against the analytic Jacobian.
TEST(Gas, FluxJacobianMatchesFiniteDifferences) {
  const State q = sample_state();
  const Vec3 S(0.3, -1.1, 0.45);
  const double sg = 0.27;
  const Block A = gas::flux_jacobian(q, S, sg, 1.4);
  for (int c = 0; c < 5; ++c) {
    State dq = State::Zero();
    const double h = 1e-6 * std::max(1.0, std::abs(q[c]));
    dq[c] = h;
    const State fd = (gas::flux(q + dq, S, sg, 1.4) - gas::flux(q - dq, S, sg, 1.4)) / (2 * h);
    for (int r = 0; r < 5; ++r) EXPECT_NEAR(A(r, c), fd[r], 1e-7 * (1 + std::abs(fd[r]))) << r << "," << c;
  }
}

TEST(Gas, WallFluxJacobianMatchesFiniteDifferences) {
  const State q = sample_state();
  const Vec3 S(0.1, 0.2, -0.9);
  const double sg = -0.13;
  auto wall = [&](const State& x) {
    State f = State::Zero();
    const double p = gas::pressure(x, 1.4);
    f.segment<3>(1) = p * S;
    f[4] = p * sg;
    return f;
  };
  const Block J = gas::wall_flux_jacobian(q, S, sg, 1.4);
  for (int c = 0; c < 5; ++c) {
    State dq = State::Zero();
    dq[c] = 1e-6;
    const State fd = (wall(q + dq) - wall(q - dq)) / 2e-6;
    for (int r = 0; r < 5; ++r) EXPECT_NEAR(J(r, c), fd[r], 1e-8);
  }
}

// Homogeneity of the Euler flux: F(Q) = A(Q) Q for a static face.
TEST(Gas, FluxIsHomogeneousOfDegreeOne) {
  const State q = sample_state();
  const Vec3 S(0.6, 0.2, -0.3);
  const State f = gas::flux(q, S, 0.0, 1.4);
  const State aq = gas::flux_jacobian(q, S, 0.0, 1.4) * q;
  EXPECT_LT((f - aq).norm(), 1e-12 * f.norm());
}

TEST(Gas, SpectralRadiusIsLargestEigenvalue) {
  const State q = sample_state();
  const Vec3 S(0.3, -1.1, 0.45);
  const Block A = gas::flux_jacobian(q, S, 0.2, 1.4);
  const Eigen::VectorXcd ev = A.eigenvalues();
  double m = 0.0;
  for (int n = 0; n < 5; ++n) m = std::max(m, std::abs(ev[n]));
  EXPECT_NEAR(m, gas::spectral_radius(q, S, 0.2, 1.4), 1e-10);
}

}  // namespace
}  // namespace wr
