// The upwind scheme's parts: Roe's flux (consistency, upwinding, conservation)
// and the MUSCL limiters (TVD region, symmetry, extrema).
#include <gtest/gtest.h>

#include "core/flow/gas.hpp"
#include "core/flow/upwind_residual.hpp"

namespace wr {
namespace {

constexpr double g = 1.4;

TEST(RoeFlux, EqualsThePhysicalFluxForEqualStates) {
  for (const double sg : {0.0, 0.37, -0.8}) {
    const State q = gas::conservative(1.3, Vec3(0.9, -0.4, 0.7), 0.8, g);
    const Vec3 S(0.3, -1.1, 0.45);
    const State d = roe_flux(q, q, S, sg, g) - gas::flux(q, S, sg, g);
    EXPECT_LT(d.norm(), 1e-14) << "sg " << sg;
  }
}

// All waves leave through the face in +S: the flux is the left state's alone.
TEST(RoeFlux, SupersonicFlowTakesTheUpstreamFlux) {
  const Vec3 S(0.0, 0.6, 0.8);
  const State qL = gas::conservative(1.0, 2.5 * S.normalized() * std::sqrt(g * 1.0 / 1.0), 1.0, g);
  const State qR = gas::conservative(1.1, 2.4 * S.normalized() * std::sqrt(g * 1.05 / 1.1), 1.05, g);
  const State d = roe_flux(qL, qR, S, 0.0, g) - gas::flux(qL, S, 0.0, g);
  EXPECT_LT(d.norm(), 1e-12 * gas::flux(qL, S, 0.0, g).norm());
  // The same flow seen through a face moving with -0.5 of the normal speed of sound.
  const double sg = -0.5 * S.norm();
  const State dm = roe_flux(qL, qR, S, sg, g) - gas::flux(qL, S, sg, g);
  EXPECT_LT(dm.norm(), 1e-12 * gas::flux(qL, S, sg, g).norm());
}

// Conservation: the flux leaving one cell enters its neighbour (the face seen
// from the other side has -S and -sg).
TEST(RoeFlux, IsTheSameFluxSeenFromEitherSide) {
  const State qL = gas::conservative(1.2, Vec3(0.3, 0.1, -0.2), 0.9, g);
  const State qR = gas::conservative(0.7, Vec3(-0.4, 0.5, 0.3), 0.6, g);
  const Vec3 S(0.4, -0.2, 1.1);
  const double sg = 0.15;
  const State d = roe_flux(qL, qR, S, sg, g) + roe_flux(qR, qL, -S, -sg, g);
  EXPECT_LT(d.norm(), 1e-14);
}

TEST(Limiter, StaysInTheTvdRegionAndVanishesAtExtrema) {
  for (const Limiter l : {Limiter::van_albada, Limiter::minmod}) {
    EXPECT_EQ(limited_slope(1.0, -2.0, l), 0.0);
    EXPECT_EQ(limited_slope(0.0, 3.0, l), 0.0);
    EXPECT_DOUBLE_EQ(limited_slope(0.5, 0.5, l), 0.5);  // a smooth ramp is kept
    for (double a : {0.1, 0.7, 2.0, 9.0})
      for (double b : {0.05, 0.3, 1.0, 5.0}) {
        const double s = limited_slope(a, b, l);
        EXPECT_GE(s, 0.0);
        EXPECT_LE(s, 2.0 * std::min(a, b) + 1e-15) << a << " " << b;  // TVD (Sweby's region)
        EXPECT_DOUBLE_EQ(s, limited_slope(b, a, l));                  // symmetric
        EXPECT_DOUBLE_EQ(-s, limited_slope(-a, -b, l));               // odd
      }
  }
  EXPECT_DOUBLE_EQ(limited_slope(0.2, 3.0, Limiter::minmod), 0.2);
  EXPECT_EQ(limited_slope(0.2, 3.0, Limiter::none), 0.0);
}

}  // namespace
}  // namespace wr
