// Harmonic balance: the spectral derivative, a linear problem with a known periodic
// solution, and the periodic forced-roll flow against the time march of the same grid.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>

#include "core/coupling/simulation.hpp"
#include "core/flow/harmonic_balance.hpp"
#include "core/grid/deformation.hpp"
#include "tests/helpers.hpp"

namespace wr {
namespace {

// The spectral derivative of 2K + 1 instances is exact for every harmonic up to K,
// and the trigonometric interpolant reproduces such a signal between the instances.
TEST(HarmonicBalance, TheSpectralDerivativeIsExactForResolvedHarmonics) {
  const double w = 1.7;
  auto f = [w](double t) {
    return 0.3 + std::sin(w * t) - 0.5 * std::cos(2 * w * t) + 0.2 * std::sin(2 * w * t);
  };
  auto df = [w](double t) {
    return w * std::cos(w * t) + w * std::sin(2 * w * t) + 0.4 * w * std::cos(2 * w * t);
  };
  for (int K : {2, 3, 6}) {
    const int n = 2 * K + 1;
    const Eigen::MatrixXd D = spectral_derivative(n, w);
    Eigen::VectorXd v(n);
    std::vector<double> samples(static_cast<size_t>(n));
    for (int m = 0; m < n; ++m) samples[static_cast<size_t>(m)] = v(m) = f(m * 2 * kPi / w / n);
    const Eigen::VectorXd d = D * v;
    for (int m = 0; m < n; ++m) EXPECT_NEAR(d(m), df(m * 2 * kPi / w / n), 1e-12) << "K " << K;
    for (double t : {0.1, 1.3, 2.9})
      EXPECT_NEAR(trigonometric_interpolate(samples, w, t), f(t), 1e-12);
    EXPECT_NEAR(D.rowwise().sum().cwiseAbs().maxCoeff(), 0.0,
                1e-12);  // a constant has no derivative
  }
  // K = 1 cannot hold the second harmonic: its derivative there is wrong by O(1).
  const Eigen::MatrixXd D1 = spectral_derivative(3, w);
  Eigen::VectorXd v1(3);
  for (int m = 0; m < 3; ++m) v1(m) = f(m * 2 * kPi / w / 3);
  EXPECT_GT(std::abs((D1 * v1)(0) - df(0.0)), 0.1);
}

// An even number of instances (the half-wave symmetric mode's 2K + 2): exact to harmonic
// N/2 - 1; the Nyquist harmonic N/2, a cosine, has zero derivative at the instances, and
// the interpolant carries it once.
TEST(HarmonicBalance, TheEvenSpectralDerivativeIsExactBelowTheNyquistHarmonic) {
  const double w = 1.3;
  for (int n : {4, 6, 8, 10}) {
    const int top = n / 2 - 1;
    auto f = [&](double t) { return 0.2 + std::sin(w * t) + 0.3 * std::cos(top * w * t + 0.4); };
    auto df = [&](double t) {
      return w * std::cos(w * t) - 0.3 * top * w * std::sin(top * w * t + 0.4);
    };
    const Eigen::MatrixXd D = spectral_derivative(n, w);
    Eigen::VectorXd v(n), nyq(n);
    std::vector<double> samples(static_cast<size_t>(n)), nyquist(static_cast<size_t>(n));
    for (int m = 0; m < n; ++m) {
      const double t = m * 2 * kPi / w / n;
      samples[static_cast<size_t>(m)] = v(m) = f(t);
      nyquist[static_cast<size_t>(m)] = nyq(m) = std::cos(0.5 * n * w * t);
    }
    const Eigen::VectorXd d = D * v;
    for (int m = 0; m < n; ++m) EXPECT_NEAR(d(m), df(m * 2 * kPi / w / n), 1e-12) << "N " << n;
    EXPECT_LT((D * nyq).cwiseAbs().maxCoeff(), 1e-12) << "N " << n;
    for (double t : {0.1, 1.3, 2.9}) {
      EXPECT_NEAR(trigonometric_interpolate(samples, w, t), f(t), 1e-12);
      EXPECT_NEAR(trigonometric_interpolate(nyquist, w, t), std::cos(0.5 * n * w * t), 1e-12);
    }
  }
}

// q' + a q = cos(w t) + 0.4 sin(2 w t): the harmonic-balance equations (D + a I) q = f
// give the periodic solution to round-off once K reaches the forcing's harmonics.
TEST(HarmonicBalance, ALinearProblemIsExactOnceItsHarmonicsAreResolved) {
  const double a = 0.8, w = 2.3;
  auto exact = [&](double t) {
    // Each harmonic k: amplitude / (a + i k w).
    const std::complex<double> h1 = 1.0 / std::complex<double>(a, w);
    const std::complex<double> h2 =
        std::complex<double>(0.0, -0.4) / std::complex<double>(a, 2 * w);
    return (h1 * std::exp(std::complex<double>(0.0, w * t))).real() +
           (h2 * std::exp(std::complex<double>(0.0, 2 * w * t))).real();
  };
  double err_k1 = 0.0;
  for (int K : {1, 2, 4, 8}) {
    const int n = 2 * K + 1;
    Eigen::MatrixXd M = spectral_derivative(n, w) + a * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd rhs(n);
    for (int m = 0; m < n; ++m) {
      const double t = m * 2 * kPi / w / n;
      rhs(m) = std::cos(w * t) + 0.4 * std::sin(2 * w * t);
    }
    const Eigen::VectorXd q = M.partialPivLu().solve(rhs);
    double err = 0.0;
    for (int m = 0; m < n; ++m) err = std::max(err, std::abs(q(m) - exact(m * 2 * kPi / w / n)));
    if (K == 1)
      err_k1 = err;
    else
      EXPECT_LT(err, 1e-13) << "K " << K;
  }
  EXPECT_GT(err_k1, 1e-2);  // the second harmonic aliased onto K = 1
}

// The free-frequency solve on a reduced model whose cycle is known: C_r = a1 th +
// a2 th' + a4 th^2 th' - m th'' (a van der Pol-type moment with an added inertia m)
// has first harmonics Cr_theta = a1 + m w^2 and Cr_thetadot = a2 + a4 A^2 / 4, so the
// cycle of amplitude A has w = sqrt((k - a1) / (I + m)) and lambda = a2 + a4 A^2 / 4.
TEST(HarmonicBalance, TheFreeCycleOfAReducedModelHasItsKnownFrequencyAndDamping) {
  const double I = 0.02, k = 0.0, a1 = -0.05, a2 = 0.03, a4 = -0.2, m = 0.018;
  auto derivatives = [&](double A, double w) {
    return std::make_pair(a1 + m * w * w, a2 + a4 * A * A / 4.0);
  };
  for (double A_deg : {5.0, 15.0, 22.0}) {
    const double A = deg2rad(A_deg);
    const FreeCycle c = free_cycle_at_amplitude(derivatives, I, k, A, 1.5, 1e-10);
    ASSERT_TRUE(c.converged) << A_deg;
    EXPECT_NEAR(c.frequency, std::sqrt((k - a1) / (I + m)), 1e-9);
    EXPECT_NEAR(c.damping, a2 + a4 * A * A / 4.0, 1e-12);
    // The secant's superlinear convergence: at the default tolerance (1e-5 in w), a
    // handful of flow solves.
    const FreeCycle quick = free_cycle_at_amplitude(derivatives, I, k, A, 1.5);
    EXPECT_NEAR(quick.frequency, c.frequency, 1e-5 * c.frequency);
    EXPECT_LE(quick.evaluations, 7);
  }
  // The cycle of a given damping (amplitude and frequency unknown): A = 2 sqrt((lambda -
  // a2) / a4), by Broyden's method from a guess 2-3 times off.
  for (double lambda : {0.0, 0.01, 0.025}) {
    const double A = 2.0 * std::sqrt((lambda - a2) / a4);
    const FreeCycle c =
        free_cycle_at_damping(derivatives, I, k, lambda, deg2rad(10.0), 1.0, 1e-10, 40);
    ASSERT_TRUE(c.converged) << lambda;
    EXPECT_NEAR(c.amplitude, A, 1e-9) << lambda;
    EXPECT_NEAR(c.frequency, std::sqrt((k - a1) / (I + m)), 1e-9) << lambda;
    EXPECT_NEAR(c.damping, lambda, 1e-12) << lambda;
    // At the default tolerance (1e-4 relative) a dozen flow solves or fewer.
    const FreeCycle quick = free_cycle_at_damping(derivatives, I, k, lambda, deg2rad(10.0), 1.0);
    ASSERT_TRUE(quick.converged) << lambda;
    EXPECT_NEAR(quick.amplitude, A, 1e-3 * A) << lambda;
    EXPECT_LE(quick.evaluations, 12) << lambda;
    EXPECT_EQ(quick.amplitudes.size(), static_cast<size_t>(quick.evaluations));
  }
  // A start frequency a fifth off a cycle whose damping moves with the frequency (as the
  // closed loop's does with the flaps): corrected first at the start amplitude (a secant
  // on the roll's balance), the Broyden steps then stay near the cycle.
  {
    const double c1 = -0.072, b2 = 0.0004, b4 = -0.2, bw = 0.004, w_star = std::sqrt(-c1 / I);
    auto shifted = [&](double A, double w) {
      return std::make_pair(c1, b2 + b4 * A * A / 4.0 + bw * (w * w - w_star * w_star));
    };
    const FreeCycle c = free_cycle_at_damping(shifted, I, 0.0, 0.0, deg2rad(8.0), 1.5);
    std::printf("start frequency 21 %% low: %d flow solves, A %.4f deg (%.4f), w %.5f (%.5f)\n",
                c.evaluations, rad2deg(c.amplitude), rad2deg(2.0 * std::sqrt(-b2 / b4)),
                c.frequency, w_star);
    ASSERT_TRUE(c.converged);
    EXPECT_NEAR(c.amplitude, 2.0 * std::sqrt(-b2 / b4), 1e-3 * c.amplitude);
    EXPECT_NEAR(c.frequency, w_star, 1e-4 * w_star);
    EXPECT_LE(c.evaluations, 8);  // Broyden alone from w = 1.5: 9
  }
  // A damping above the small-amplitude value a2 has no cycle: the amplitude falls to
  // zero, refused as NoLimitCycle (the tuner's wing at rest), naming the key.
  try {
    free_cycle_at_damping(derivatives, I, k, a2 + 0.01, deg2rad(10.0), 1.0);
    ADD_FAILURE() << "a damping above onset found a cycle";
  } catch (const NoLimitCycle& e) {
    EXPECT_EQ(e.key(), "dynamics.damping");
  }
  // Flat and scattered below the damping sought (an unconverged flow's scatter on a
  // balance flat in A): the steps turn back before the amplitude reaches zero, but the
  // damping at the smallest amplitude met lies below the one sought, so no cycle either.
  auto flat = [&](double A, double w) {
    return std::make_pair(a1 + m * w * w, -0.005 + 3e-4 * std::cos(400.0 * A));
  };
  try {
    const FreeCycle c = free_cycle_at_damping(flat, I, k, 0.0, deg2rad(8.0), 1.0);
    ADD_FAILURE() << "a cycle at " << rad2deg(c.amplitude) << " deg below onset";
  } catch (const NoLimitCycle& e) {
    EXPECT_EQ(e.key(), "dynamics.damping");
    std::printf("flat balance below the damping sought: %s\n", e.what());
  }
  // A cycle not reached in the flow solves allowed is refused too, but not as one that
  // vanishes: the tuner scores it as failed.
  try {
    free_cycle_at_damping(derivatives, I, k, 0.01, deg2rad(10.0), 1.0, 1e-10, 4);
    ADD_FAILURE() << "converged in 4 flow solves";
  } catch (const NoLimitCycle&) {
    ADD_FAILURE() << "a cycle not converged taken for one that vanishes";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "dynamics.damping");
  }
  // No restoring moment (k - Cr_theta <= 0): refused, naming the key.
  auto unstable = [](double, double) { return std::make_pair(0.01, 0.0); };
  EXPECT_THROW(free_cycle_at_amplitude(unstable, I, 0.0, 0.1, 1.5), InputError);
}

// The roll's higher harmonics of a free cycle: for a moment whose first harmonic holds
// the cycle theta = A sin(w t) and which carries a second and third harmonic, the roll
// with add_roll_harmonics' harmonics satisfies I theta'' + lambda theta' + k theta = C_r
// exactly at every time (each harmonic through its own transfer function).
TEST(HarmonicBalance, TheRollsHigherHarmonicsAnswerTheMomentsHarmonics) {
  const double I = 0.02, lambda = 0.004, k = 0.3, A = deg2rad(20.0), w = 1.6;
  // First harmonic balanced: (k - I w^2) A = c1, lambda w A = c2.
  const double c1 = (k - I * w * w) * A, c2 = lambda * w * A;
  auto moment = [&](double t) {
    return 0.0 + c1 * std::sin(w * t) + c2 * std::cos(w * t) + 0.004 * std::cos(2 * w * t) -
           0.003 * std::sin(2 * w * t) + 0.002 * std::cos(3 * w * t) + 0.0015 * std::sin(3 * w * t);
  };
  FreeCycle c;
  c.amplitude = A;
  c.frequency = w;
  const int N = 7;
  std::vector<double> samples;
  for (int m = 0; m < N; ++m) samples.push_back(moment(2 * kPi / w * m / N));
  add_roll_harmonics(c, samples, I, lambda, k);
  ASSERT_EQ(c.harmonic_amplitudes.size(), 4u);
  EXPECT_GT(c.harmonic_amplitudes[2], 0.0);
  for (double t : {0.0, 0.37, 1.1, 2.9, 3.7}) {
    double acc = 0.0;
    const RollState s = cycle_roll(c, t, &acc);
    EXPECT_NEAR(I * acc + lambda * s.rate + k * s.theta, moment(t), 1e-13) << t;
  }
  // A half-wave-symmetric cycle: the even harmonics (here the moment's second) left out.
  FreeCycle odd = c;
  add_roll_harmonics(odd, samples, I, lambda, k, true);
  EXPECT_EQ(odd.harmonic_amplitudes[2], 0.0);
  EXPECT_DOUBLE_EQ(odd.harmonic_amplitudes[3], c.harmonic_amplitudes[3]);
  // The peak amplitude differs from A by no more than the harmonics' sum.
  double sum = 0.0;
  for (double a : c.harmonic_amplitudes) sum += a;
  EXPECT_LE(std::abs(c.peak_amplitude - A), sum + 1e-15);
  EXPECT_GT(std::abs(c.peak_amplitude - A), 0.0);
}

SimulationOptions forced(double frequency, double amplitude_deg) {
  SimulationOptions o;
  o.grid.ni = 24;
  o.grid.nj = 20;
  o.flow.alpha_deg = 35.0;
  o.solver.steady = false;
  o.solver.max_iters = 1500;
  o.solver.residual_drop = 6.0;
  o.solver.subiterations = 6;
  o.motion.kind = MotionKind::forced_roll;
  o.motion.amplitude_deg = amplitude_deg;
  o.motion.frequency = frequency;
  o.motion.analysis.skip_cycles = 2;
  o.time.dt = 2 * kPi / frequency / 200;
  o.time.t_end = 5 * 2 * kPi / frequency;
  o.reference.area = o.geometry.planform_area();
  return o;
}

ForcedRollDerivatives harmonic_balance(SimulationOptions o, int K, int anderson = 0,
                                       int* iterations = nullptr) {
  o.time_method = SimulationOptions::TimeMethod::harmonic_balance;
  o.harmonic_balance.harmonics = K;
  o.harmonic_balance.residual_drop = 9.0;
  o.harmonic_balance.max_iters = 6000;
  o.harmonic_balance.anderson = anderson;
  CoupledSimulation sim(o);
  EXPECT_EQ(sim.run(), RunStatus::finished);
  const RunSummary s = sim.summary();
  EXPECT_TRUE(s.harmonic_balance_drop && *s.harmonic_balance_drop > 8.9) << "K " << K;
  // Held half-wave symmetric: 2K + 2 instances, the second half the mirror images.
  EXPECT_EQ(s.harmonic_balance_instances.value_or(0),
            o.solver.impose_symmetry ? 2 * K + 2 : 2 * K + 1);
  if (iterations) *iterations = s.harmonic_balance_iterations.value_or(0);
  return *s.forced_roll;
}

ForcedRollDerivatives march(SimulationOptions o, int steps_per_cycle) {
  o.time.dt = 2 * kPi / o.motion.frequency / steps_per_cycle;
  CoupledSimulation sim(o);
  EXPECT_EQ(sim.run(), RunStatus::finished);
  return *sim.summary().forced_roll;
}

// The periodic forced-roll flow by harmonic balance against the time march of the
// same grid (24 x 20, alpha 35, 2 degrees at frequency 2): the march at 200 and 400
// steps a cycle, Richardson-extrapolated in dt (BDF2), against K = 1 and K = 4.  K = 4
// agrees to 1 % in the derivatives and the energy; K = 1 (one harmonic, no room for
// the moment's second) is several times further off in the damping.
TEST(HarmonicBalance, ForcedRollMatchesTheTimeMarchOnACoarseGrid) {
  const SimulationOptions o = forced(2.0, 2.0);
  const ForcedRollDerivatives m1 = march(o, 200), m2 = march(o, 400);
  ASSERT_TRUE(m1.ok && m2.ok);
  auto extrapolate = [](double a, double b) { return b + (b - a) / 3.0; };
  const double ref_theta = extrapolate(m1.Cr_theta, m2.Cr_theta),
               ref_dot = extrapolate(m1.Cr_thetadot, m2.Cr_thetadot);
  const double ref_energy = extrapolate(m1.energy_per_cycle, m2.energy_per_cycle);
  const ForcedRollDerivatives k1 = harmonic_balance(o, 1), k4 = harmonic_balance(o, 4);
  std::printf("march (dt -> 0): Cr_theta %.6f Cr_thetadot %.6f; K 1: %.6f %.6f; K 4: %.6f %.6f\n",
              ref_theta, ref_dot, k1.Cr_theta, k1.Cr_thetadot, k4.Cr_theta, k4.Cr_thetadot);
  EXPECT_NEAR(k4.Cr_theta, ref_theta, 0.01 * std::abs(ref_theta));
  EXPECT_NEAR(k4.Cr_thetadot, ref_dot, 0.01 * std::abs(ref_dot));
  EXPECT_NEAR(k4.energy_per_cycle, ref_energy, 0.01 * std::abs(ref_energy));
  EXPECT_GT(std::abs(k1.Cr_thetadot - ref_dot), 3.0 * std::abs(k4.Cr_thetadot - ref_dot));
  // Held half-wave symmetric (solver.impose_symmetry: 2K + 2 instances, K + 1 solved):
  // the same discretisation in K, so K = 4 is as close to the march as free K = 4, and
  // K = 1 carries the same error as free K = 1 (the moment's second harmonic).
  SimulationOptions os = o;
  os.solver.impose_symmetry = true;
  const ForcedRollDerivatives s1 = harmonic_balance(os, 1), s4 = harmonic_balance(os, 4);
  std::printf("held half-wave symmetric: K 1 %.6f %.6f; K 4 %.6f %.6f\n", s1.Cr_theta,
              s1.Cr_thetadot, s4.Cr_theta, s4.Cr_thetadot);
  EXPECT_NEAR(s4.Cr_theta, ref_theta, 0.01 * std::abs(ref_theta));
  EXPECT_NEAR(s4.Cr_thetadot, ref_dot, 0.01 * std::abs(ref_dot));
  EXPECT_NEAR(s4.energy_per_cycle, ref_energy, 0.01 * std::abs(ref_energy));
  EXPECT_NEAR(s1.Cr_thetadot, k1.Cr_thetadot, 0.1 * std::abs(k1.Cr_thetadot - ref_dot));
}

// solver.impose_symmetry holds the instances half-wave symmetric, Q(t_n + T/2) =
// mirror(Q(t_n)) (the instances' interpolant at t_n + T/2, the mirror cell, the side
// momentum reversed), to round-off, and the motion must be a roll about zero.
TEST(HarmonicBalance, TheHalfWaveSymmetryHoldsOnTheInstances) {
  SimulationOptions o = forced(2.0, 2.0);
  o.solver.impose_symmetry = true;
  o.time_method = SimulationOptions::TimeMethod::harmonic_balance;
  o.harmonic_balance.harmonics = 2;
  o.harmonic_balance.residual_drop = 8.0;
  o.harmonic_balance.max_iters = 4000;
  CoupledSimulation sim(o);
  ASSERT_EQ(sim.run(), RunStatus::finished);
  EXPECT_GT(sim.summary().harmonic_balance_drop.value_or(0.0), 7.9);
  const HarmonicBalance& hb = *sim.harmonic_balance();
  const Grid& g = hb.solver(0).grid();
  const int N = hb.instances();
  const double T = 2.0 * kPi / hb.omega();
  double worst = 0.0, scale = 0.0, asym = 0.0;
  for (int j = 0; j < g.nj(); ++j)
    for (int i = 0; i < g.ni(); ++i)
      for (int e = 0; e < 5; ++e) {
        std::vector<double> f(static_cast<size_t>(N));
        for (int b = 0; b < N; ++b)
          f[static_cast<size_t>(b)] = hb.solver(b).q(g.mirror_i(i), j, 0)[e];
        for (int a = 0; a < N; ++a) {
          const double shifted = (e == 2 ? -1.0 : 1.0) *
                                 trigonometric_interpolate(f, hb.omega(), hb.time(a) + 0.5 * T);
          const double here = hb.solver(a).q(i, j, 0)[e];
          worst = std::max(worst, std::abs(shifted - here));
          scale = std::max(scale, std::abs(here));
          asym = std::max(asym, std::abs(f[static_cast<size_t>(a)] * (e == 2 ? -1.0 : 1.0) - here));
        }
      }
  std::printf(
      "half-wave symmetry: %.3e of %.3e (the instances themselves differ from their mirrors by "
      "%.3e)\n",
      worst, scale, asym);
  EXPECT_LT(worst, 1e-12 * scale);
  EXPECT_GT(asym, 1e-4 * scale);  // the flow does move: each instance is not its own mirror
  // The mirror images are not iterated: they must satisfy their own equations (their
  // residual with the spectral source of all the instances) as the solved ones do.  The
  // same images with the side momentum left unreversed do not: the check can fail.
  const Eigen::MatrixXd D = spectral_derivative(N, hb.omega());
  auto residual = [&](int n, bool flip) {
    std::vector<std::vector<State>> q(static_cast<size_t>(N));
    for (int m = 0; m < N; ++m) {
      hb.solver(m).interior_state(q[static_cast<size_t>(m)]);
      if (!flip && m >= N / 2)
        for (State& c : q[static_cast<size_t>(m)]) c[2] = -c[2];
    }
    std::vector<State> source(q.front().size(), State::Zero());
    for (int m = 0; m < N; ++m)
      if (m != n)
        for (size_t c = 0; c < source.size(); ++c)
          source[c] += D(n, m) * q[static_cast<size_t>(m)][c];
    FlowSolver f(g, o.flow, hb.solver(n).options());
    f.restore(hb.solver(n).snapshot());
    f.set_interior_state(q[static_cast<size_t>(n)]);
    return f.harmonic_balance_residual(hb.frame(n), source, 1.0);
  };
  double solved = 0.0, mirrored = 0.0;
  for (int n = 0; n < N / 2; ++n) solved = std::max(solved, residual(n, true));
  for (int n = N / 2; n < N; ++n) mirrored = std::max(mirrored, residual(n, true));
  const double unreversed = residual(N / 2, false);
  std::printf("residuals: solved instances %.3e, their mirror images %.3e (unreversed %.3e)\n",
              solved, mirrored, unreversed);
  EXPECT_LT(mirrored, 10.0 * solved);
  EXPECT_GT(unreversed, 1e3 * solved);
  SimulationOptions offset = o;
  offset.motion.theta_deg = 5.0;
  EXPECT_THROW(offset.validate(), InputError);
}

// The other scheme and factorisation: the upwind residual with the diagonal form, its
// harmonic balance (K = 3) against its own march (400 steps a cycle) to 1 %.
TEST(HarmonicBalance, TheUpwindSchemeWithTheDiagonalFormConvergesToItsMarch) {
  SimulationOptions o = forced(2.0, 2.0);
  o.solver.scheme = FluxScheme::upwind;
  o.solver.factorization = FactorizationKind::diagonal;
  const ForcedRollDerivatives m = march(o, 400), k3 = harmonic_balance(o, 3);
  std::printf("upwind, diagonal: march Cr_theta %.6f Cr_thetadot %.6f; K 3: %.6f %.6f\n",
              m.Cr_theta, m.Cr_thetadot, k3.Cr_theta, k3.Cr_thetadot);
  EXPECT_NEAR(k3.Cr_theta, m.Cr_theta, 0.01 * std::abs(m.Cr_theta));
  EXPECT_NEAR(k3.Cr_thetadot, m.Cr_thetadot, 0.01 * std::abs(m.Cr_thetadot));
}

// Anderson acceleration (KINSOL's fixed-point solver) of the same pseudo-time
// iteration: the same periodic flow (both to 9 orders), in fewer iterations.
TEST(HarmonicBalance, AndersonAccelerationReachesTheSameFlowInFewerIterations) {
  const SimulationOptions o = forced(2.0, 2.0);
  int plain = 0, accelerated = 0;
  const ForcedRollDerivatives a = harmonic_balance(o, 2, 0, &plain),
                              b = harmonic_balance(o, 2, 5, &accelerated);
  std::printf("K 2: %d iterations plain, %d with Anderson (depth 5); Cr_thetadot %.8f %.8f\n",
              plain, accelerated, a.Cr_thetadot, b.Cr_thetadot);
  EXPECT_NEAR(b.Cr_theta, a.Cr_theta, 1e-6 * std::abs(a.Cr_theta));
  EXPECT_NEAR(b.Cr_thetadot, a.Cr_thetadot, 1e-6 * std::abs(a.Cr_thetadot));
  EXPECT_LT(accelerated, plain / 2);
}

// A combination that comes back not physical ends the acceleration: the plain iteration
// finishes from the last image, to the same flow, and the run says so in one warning.
TEST(HarmonicBalance, AnAndersonBreakdownEndsInThePlainIterationAtTheSameFlow) {
  SimulationOptions o = forced(2.0, 2.0);
  int accelerated = 0;
  const ForcedRollDerivatives a = harmonic_balance(o, 2, 5, &accelerated);
  o.time_method = SimulationOptions::TimeMethod::harmonic_balance;
  o.harmonic_balance.harmonics = 2;
  o.harmonic_balance.residual_drop = 9.0;
  o.harmonic_balance.max_iters = 6000;
  o.harmonic_balance.anderson = 5;
  o.harmonic_balance.anderson_fault_at = o.harmonic_balance.cfl_ramp + 10;
  CoupledSimulation sim(o);
  ASSERT_EQ(sim.run(), RunStatus::finished);
  const RunSummary s = sim.summary();
  ASSERT_TRUE(s.forced_roll && s.harmonic_balance_drop);
  const ForcedRollDerivatives& b = *s.forced_roll;
  const int iterations = s.harmonic_balance_iterations.value_or(0);
  std::printf(
      "K 2, Anderson broken down at iteration %d: %d iterations (%d unbroken); "
      "Cr_thetadot %.8f (%.8f)\n",
      o.harmonic_balance.anderson_fault_at, iterations, accelerated, b.Cr_thetadot, a.Cr_thetadot);
  EXPECT_GT(*s.harmonic_balance_drop, 8.9);
  EXPECT_NEAR(b.Cr_theta, a.Cr_theta, 1e-6 * std::abs(a.Cr_theta));
  EXPECT_NEAR(b.Cr_thetadot, a.Cr_thetadot, 1e-6 * std::abs(a.Cr_thetadot));
  EXPECT_GT(iterations, accelerated);  // the plain iteration is slower
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings.front().find("Anderson acceleration broke down"), std::string::npos)
      << s.warnings.front();
}

// The flaps' deforming instances keep the geometric conservation law.  Instances of a
// single-harmonic deflection X(t) = X0 + sin(w t) (X5 - X0) (X5 the grid at 5 degrees):
// a conical cell's volume is quadratic in its in-plane corners, so at K = 3 the cells'
// dV/dt from the faces' swept-volume rates equals the spectral derivative of the
// instances' volumes to round-off; and a uniform flow (the wall replaced by far field)
// stays uniform to round-off through the iteration.
TEST(HarmonicBalance, AUniformFlowStaysUniformOnTheFlapsDeformingInstances) {
  const auto geo = testing::delta();
  const Grid grid = Grid::conical(geo, testing::grid(48, 40, 1.5));
  FlapDeformer def(grid, geo.semi_span(), 1.4, DeformationOptions{});
  for (int n = 1; n <= 50; ++n) def.advance(deg2rad(5.0), 0.01);
  const std::vector<Vec3> X5 = def.points(), X0 = grid.points();
  const double w = 6.7;
  auto deform = [&](double t) {
    std::vector<Vec3> X = X0;
    for (size_t p = 0; p < X.size(); ++p) X[p] += std::sin(w * t) * (X5[p] - X0[p]);
    return X;
  };
  SolverOptions o;
  o.far_field_wall = true;
  FlowSolver start(grid, testing::flow(1.4, 35.0), o);
  const State ref = start.flow().state(0.0);
  start.set_uniform(ref);
  HarmonicBalanceOptions h;
  h.harmonics = 3;
  h.max_iters = 30;
  h.residual_drop = 15.0;
  HarmonicBalance hb(
      grid, start.flow(), o, start, [](double) { return RollState{}; }, w, h, deform);
  const int N = hb.instances();
  const Eigen::MatrixXd D = spectral_derivative(N, w);
  double rate_max = 0.0, gcl_worst = 0.0;
  for (int m = 0; m < N; ++m) {
    const std::vector<double>& dvdt = hb.solver(m).instance_volume_rate();
    ASSERT_EQ(dvdt.size(), static_cast<size_t>(grid.cells()));
    for (int j = 0; j < grid.nj(); ++j)
      for (int i = 0; i < grid.ni(); ++i) {
        double dV = 0.0;
        for (int l = 0; l < N; ++l) dV += D(m, l) * hb.solver(l).grid().volume(i, j, 0);
        const double V = hb.solver(m).grid().volume(i, j, 0),
                     r = dvdt[static_cast<size_t>(grid.ni() * j + i)];
        rate_max = std::max(rate_max, std::abs(r) / V);
        gcl_worst = std::max(gcl_worst, std::abs(r - dV) / V);
      }
  }
  EXPECT_GT(rate_max, 1e-2);  // the cells really change their volume
  EXPECT_LT(gcl_worst, 1e-9 * rate_max);
  hb.solve();
  double worst = 0.0;
  for (int m = 0; m < N; ++m)
    for (int j = 0; j < grid.nj(); ++j)
      for (int i = 0; i < grid.ni(); ++i)
        worst = std::max(worst, (hb.solver(m).q(i, j, 0) - ref).norm() / ref.norm());
  std::printf(
      "largest |dV/dt| / V %.3e; its departure from D V %.3e; after 30 iterations the largest "
      "deviation "
      "from the uniform state %.3e\n",
      rate_max, gcl_worst, worst);
  EXPECT_LT(worst, 1e-12);
}

// The residual is mirror-equivariant in the rolling frame: the mirror image of a field
// (y -> -y, the side momentum reversed) in the frame (-theta, -theta') has the mirror
// image of the residual of the field in (theta, theta').  The half-wave symmetry of a
// forced roll's periodic flow rests on it.
TEST(HarmonicBalance, TheResidualIsMirrorEquivariantInTheRollingFrame) {
  const auto geo = testing::delta();
  const Grid grid = Grid::conical(geo, testing::grid(24, 20, 1.5));
  SolverOptions o;
  o.max_iters = 200;
  FlowSolver s(grid, testing::flow(1.4, 35.0), o);
  s.set_uniform(s.flow().state(0.0));
  s.solve_steady(RollState{});
  for (int j = 0; j < grid.nj(); ++j)
    for (int i = 0; i < grid.ni(); ++i) {  // an asymmetric disturbance
      State& q = s.q(i, j, 0);
      q[0] *= 1.0 + 0.01 * std::sin(0.3 * i + 0.2 * j);
      q[2] += 0.01 * std::cos(0.5 * i);
      q[3] += 0.005 * std::sin(0.7 * i + j);
    }
  FlowSolver m(grid, s.flow(), o);
  m.set_uniform(s.flow().state(0.0));
  for (int j = 0; j < grid.nj(); ++j)
    for (int i = 0; i < grid.ni(); ++i) {
      State q = s.q(grid.mirror_i(i), j, 0);
      q[2] = -q[2];
      m.q(i, j, 0) = q;
    }
  for (const RollState a :
       {RollState{0.0, 0.0}, RollState{0.05, 0.0}, RollState{0.0, 0.1}, RollState{0.05, 0.1}}) {
    std::vector<State> Ra(static_cast<size_t>(grid.cells())), Rb(Ra.size());
    s.residual(a, Ra);
    m.residual(RollState{-a.theta, -a.rate}, Rb);
    double worst = 0.0, scale = 0.0;
    for (int j = 0; j < grid.nj(); ++j)
      for (int i = 0; i < grid.ni(); ++i) {
        State x = Ra[static_cast<size_t>(grid.mirror_i(i) + grid.ni() * j)];
        x[2] = -x[2];
        worst = std::max(worst, (x - Rb[static_cast<size_t>(i + grid.ni() * j)]).norm());
        scale = std::max(scale, x.norm());
      }
    std::printf("theta %.2f rate %.2f: |M R(Q) - R(M Q)| %.3e of %.3e\n", a.theta, a.rate, worst,
                scale);
    EXPECT_LT(worst, 1e-12 * scale);
  }
}

// The free wing of I 0.02 (no spring, no damping) on 24 x 20, its 15-degree cycle by
// harmonic balance at K harmonics (Anderson, 6 orders).
SimulationOptions free_cycle(int K) {
  SimulationOptions o = forced(2.0, 2.0);
  o.motion = MotionOptions{};
  o.motion.kind = MotionKind::free_roll;
  o.dynamics.roll.inertia = 0.02;
  o.dynamics.roll.damping = 0.0;
  o.dynamics.roll.stiffness = 0.0;
  o.cycle_amplitude_deg = 15.0;
  o.time_method = SimulationOptions::TimeMethod::harmonic_balance;
  o.harmonic_balance.harmonics = K;
  o.harmonic_balance.residual_drop = 6.0;
  o.harmonic_balance.anderson = 5;
  return o;
}

// A free cycle's flow solves after the first start from the last periodic flow
// (solver.harmonic_balance_warm_start, the default) and iterate to the residual the first
// reached: the same cycle (24 x 20, 15 degrees, K = 1), in fewer iterations.
TEST(HarmonicBalance, AWarmStartFindsTheSameCycleInFewerIterations) {
  const SimulationOptions o = free_cycle(1);
  auto cycle = [&](bool warm) {
    SimulationOptions c = o;
    c.harmonic_balance.warm_start = warm;
    CoupledSimulation sim(c);
    EXPECT_EQ(sim.run(), RunStatus::finished);
    const RunSummary s = sim.summary();
    EXPECT_TRUE(s.harmonic_balance_cycle && s.harmonic_balance_cycle->converged);
    EXPECT_GT(s.harmonic_balance_drop.value_or(0.0), 5.99);  // from the cold start, both
    return std::make_pair(s.harmonic_balance_cycle.value_or(FreeCycle{}),
                          s.harmonic_balance_iterations.value_or(0));
  };
  const auto [cold, cold_its] = cycle(false);
  const auto [warm, warm_its] = cycle(true);
  std::printf(
      "cold: frequency %.6f damping %.6f, %d flow solves, %d iterations; warm: %.6f %.6f, %d, %d\n",
      cold.frequency, cold.damping, cold.evaluations, cold_its, warm.frequency, warm.damping,
      warm.evaluations, warm_its);
  EXPECT_NEAR(warm.frequency, cold.frequency, 1e-4 * cold.frequency);
  EXPECT_NEAR(warm.damping, cold.damping, 1e-3 * std::abs(cold.damping));
  EXPECT_LT(warm_its, 3 * cold_its / 4);
}

// The free cycle's higher roll harmonics fed back into the flow
// (dynamics.cycle_harmonics_in_flow): at convergence the instances move as the cycle
// reported, A sin(w t) with its harmonics; without it they move with the first harmonic
// alone, and the reported roll is not the one the flow saw.
TEST(HarmonicBalance, TheFreeCyclesInstancesMoveWithItsHarmonics) {
  SimulationOptions o = free_cycle(3);
  o.solver.impose_symmetry = true;
  auto run = [&](bool in_flow, double* harmonic) {
    SimulationOptions c = o;
    c.cycle_harmonics_in_flow = in_flow;
    CoupledSimulation sim(c);
    EXPECT_EQ(sim.run(), RunStatus::finished);
    const FreeCycle cycle = sim.summary().harmonic_balance_cycle.value_or(FreeCycle{});
    EXPECT_TRUE(cycle.converged);
    *harmonic = cycle.harmonic_amplitudes.size() > 3 ? cycle.harmonic_amplitudes[3] : 0.0;
    const HarmonicBalance& hb = *sim.harmonic_balance();
    double worst = 0.0;
    for (int n = 0; n < hb.instances(); ++n)
      worst = std::max(worst, std::abs(hb.frame(n).theta - cycle_roll(cycle, hb.time(n)).theta));
    std::printf(
        "harmonics in the flow %d: frequency %.6f, damping %.6f, third harmonic %.3e rad, "
        "instances off the cycle by %.3e rad\n",
        in_flow, cycle.frequency, cycle.damping, *harmonic, worst);
    return worst;
  };
  double h_in = 0.0, h_out = 0.0;
  const double off_in = run(true, &h_in), off_out = run(false, &h_out);
  EXPECT_GT(h_in, 1e-3 * deg2rad(15.0));  // a harmonic to see
  EXPECT_LT(off_in, 0.02 * h_in);
  EXPECT_GT(off_out, 0.5 * h_out);
}

SimulationOptions flapped(double frequency, double amplitude_deg) {
  SimulationOptions o = forced(frequency, 0.0);
  o.grid.ni = 48;  // a few cells on each flap (24 x 20 has three)
  o.grid.nj = 40;
  o.motion = MotionOptions{};
  o.motion.kind = MotionKind::fixed;
  o.motion.analysis.skip_cycles = 1;
  o.flaps.enabled = true;
  o.flaps.law.amplitude = deg2rad(amplitude_deg);
  o.flaps.law.frequency = frequency;
  o.time.t_end = 3 * 2 * kPi / frequency;
  return o;
}

// The held wing's flaps (2 degrees at frequency 2, 48 x 40): harmonic balance at K = 2,
// each instance on its own deformed grid, against the march of the same grid at 200 and
// 400 steps a cycle extrapolated in dt: the flap derivatives to 1 %.
TEST(HarmonicBalance, TheFlapsPeriodicFlowMatchesTheTimeMarchOnACoarseGrid) {
  const SimulationOptions o = flapped(2.0, 2.0);
  auto march_at = [&](int steps) {
    SimulationOptions m = o;
    m.time.dt = 2 * kPi / o.flaps.law.frequency / steps;
    CoupledSimulation sim(m);
    EXPECT_EQ(sim.run(), RunStatus::finished);
    const RunSummary s = sim.summary();
    EXPECT_TRUE(s.flap_derivatives && s.flap_derivatives->ok);
    return s.flap_derivatives.value_or(ForcedRollDerivatives{});
  };
  const ForcedRollDerivatives m1 = march_at(200), m2 = march_at(400);
  auto extrapolate = [](double a, double b) { return b + (b - a) / 3.0; };
  const double ref_delta = extrapolate(m1.Cr_theta, m2.Cr_theta),
               ref_dot = extrapolate(m1.Cr_thetadot, m2.Cr_thetadot);
  SimulationOptions h = o;
  h.time_method = SimulationOptions::TimeMethod::harmonic_balance;
  h.harmonic_balance.harmonics = 2;
  h.harmonic_balance.residual_drop = 9.0;
  h.harmonic_balance.max_iters = 6000;
  h.harmonic_balance.anderson = 5;
  CoupledSimulation sim(h);
  ASSERT_EQ(sim.run(), RunStatus::finished);
  const RunSummary s = sim.summary();
  ASSERT_TRUE(s.flap_derivatives && s.flap_derivatives->ok);
  EXPECT_FALSE(s.forced_roll);
  EXPECT_TRUE(s.harmonic_balance_drop && *s.harmonic_balance_drop > 8.9);
  const ForcedRollDerivatives& k2 = *s.flap_derivatives;
  std::printf("flaps: march (dt -> 0) Cr_delta %.6f Cr_deltadot %.6f; K 2: %.6f %.6f\n", ref_delta,
              ref_dot, k2.Cr_theta, k2.Cr_thetadot);
  EXPECT_GT(std::abs(ref_delta), 1e-3);
  EXPECT_NEAR(k2.Cr_theta, ref_delta, 0.01 * std::abs(ref_delta));
  EXPECT_NEAR(k2.Cr_thetadot, ref_dot, 0.01 * std::abs(ref_dot));

  // Held half-wave symmetric (2K + 2 instances, K + 1 solved): the second half's grids are
  // the mirror images of the first's (the undeformed grid is its own), and the flap
  // derivatives agree with the march as closely.
  SimulationOptions hs = h;
  hs.solver.impose_symmetry = true;
  CoupledSimulation sym(hs);
  ASSERT_EQ(sym.run(), RunStatus::finished);
  const RunSummary ss = sym.summary();
  ASSERT_TRUE(ss.flap_derivatives && ss.flap_derivatives->ok);
  EXPECT_EQ(ss.harmonic_balance_instances.value_or(0), 6);
  const HarmonicBalance& hb = *sym.harmonic_balance();
  const Grid& g0 = hb.solver(0).grid();
  const int ni = g0.ni();
  auto mirror_gap = [&](const Grid& a, const Grid& b) {  // max |mirror(a) - b|
    double worst = 0.0;
    for (int k = 0; k <= a.nk(); ++k)
      for (int j = 0; j <= a.nj(); ++j)
        for (int i = 0; i < ni; ++i) {
          const Vec3& p = a.point(ni / 2 - i, j, k);
          worst = std::max(worst, (Vec3(p.x(), -p.y(), p.z()) - b.point(i, j, k)).norm());
        }
    return worst;
  };
  CoupledSimulation plain(o);
  EXPECT_LT(mirror_gap(plain.grid(), plain.grid()), 1e-12);
  for (int m = 0; m < 3; ++m) {
    EXPECT_EQ(mirror_gap(hb.solver(m).grid(), hb.solver(m + 3).grid()), 0.0) << m;
    if (m > 0) {
      EXPECT_GT(mirror_gap(hb.solver(m).grid(), hb.solver(m).grid()), 1e-4) << m;
    }
  }
  const ForcedRollDerivatives& ks = *ss.flap_derivatives;
  std::printf("flaps held half-wave symmetric, K 2: %.6f %.6f\n", ks.Cr_theta, ks.Cr_thetadot);
  EXPECT_NEAR(ks.Cr_theta, ref_delta, 0.01 * std::abs(ref_delta));
  EXPECT_NEAR(ks.Cr_thetadot, ref_dot, 0.01 * std::abs(ref_dot));
}

// The key an InputError of `f` names ("" when f throws none).
std::string input_error_key(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.key();
  }
  return std::string();
}

TEST(HarmonicBalance, BadInputIsRefusedNamingTheKey) {
  auto key_of = [](const SimulationOptions& o) { return input_error_key([&] { o.validate(); }); };
  SimulationOptions o = forced(2.0, 2.0);
  o.time_method = SimulationOptions::TimeMethod::harmonic_balance;
  EXPECT_EQ(key_of(o), "");
  SimulationOptions k0 = o;
  k0.harmonic_balance.harmonics = 0;
  EXPECT_EQ(key_of(k0), "solver.harmonics");
  SimulationOptions fixed = o;
  fixed.motion.kind = MotionKind::fixed;
  EXPECT_EQ(key_of(fixed), "solver.time_method");
  SimulationOptions steady = o;
  steady.solver.steady = true;
  EXPECT_EQ(key_of(steady), "solver.time_method");
  SimulationOptions deep = o;
  deep.harmonic_balance.anderson = -1;
  EXPECT_EQ(key_of(deep), "solver.harmonic_balance_anderson");
  SimulationOptions free = o;
  free.motion.kind = MotionKind::free_roll;
  free.cycle_amplitude_deg = 0.0;  // the cycle of the study's damping
  free.cycle_amplitude_guess_deg = 95.0;
  EXPECT_EQ(key_of(free), "dynamics.cycle_amplitude_guess_deg");
  free.cycle_amplitude_guess_deg = 10.0;
  EXPECT_EQ(key_of(free), "");
  free.cycle_amplitude_deg = -1.0;
  EXPECT_EQ(key_of(free), "dynamics.cycle_amplitude_deg");
  // Flaps: the held wing's sine, or a free wing's feedback law.
  SimulationOptions flaps = flapped(2.0, 2.0);
  flaps.time_method = SimulationOptions::TimeMethod::harmonic_balance;
  EXPECT_EQ(key_of(flaps), "");
  SimulationOptions decaying = flaps;
  decaying.flaps.law.decay = FlapDecay::decaying;
  EXPECT_EQ(key_of(decaying), "flaps.law");
  SimulationOptions feedback = flaps;
  feedback.flaps.feedback = true;
  feedback.flaps.gains.max_angle = deg2rad(15.0);
  feedback.motion.kind = MotionKind::free_roll;
  EXPECT_EQ(key_of(feedback), "");
  SimulationOptions open_loop = flaps;
  open_loop.motion.kind = MotionKind::free_roll;
  EXPECT_EQ(key_of(open_loop), "flaps.law");
  SimulationOptions held_feedback = flaps;
  held_feedback.flaps.feedback = true;
  EXPECT_EQ(key_of(held_feedback), "flaps.law");
  SimulationOptions triggered = flaps;
  triggered.flaps.trigger_after = 0.5;
  EXPECT_EQ(key_of(triggered), "flaps.trigger_after");
  SimulationOptions still = flaps;
  still.flaps.law.frequency = 0.0;
  EXPECT_EQ(key_of(still), "flaps.frequency");
}

// A free wing with feedback flaps (Eq. 15, the flaps following theta21 = -Kd theta'
// through a lag): the cycle of a given amplitude on 24 x 20 (K = 1).  The reconstructed
// period must satisfy the march's own Eq. 15 (wing_flap_acceleration: the flaps'
// inertial reaction with the march's sign) at the first harmonic; the flaps' history is
// the law's response to the roll's first harmonic; and with zero gains the flaps stay
// still and the cycle is the flapless one.  An angle limit that clips the command is
// solved; a rate limit that binds, an open-loop law and the nonlinear Eq. 14 are
// refused in one line.
SimulationOptions free_feedback(double kd) {
  SimulationOptions o = forced(2.0, 2.0);
  o.motion.kind = MotionKind::free_roll;
  o.dynamics.roll = RollDynamics{0.02, 0.0, 0.0};
  o.dynamics.coupling = Coupling::subiterated;
  o.time.dt = 0.0025;
  o.time.t_end = 40.0;
  o.time_method = SimulationOptions::TimeMethod::harmonic_balance;
  o.harmonic_balance.harmonics = 1;
  o.harmonic_balance.residual_drop = 6.0;
  o.harmonic_balance.anderson = 5;
  o.cycle_amplitude_deg = 10.0;
  o.flaps.enabled = true;
  o.flaps.feedback = true;
  o.flaps.gains.kd = kd;
  o.flaps.gains.lag = 0.2;
  o.flaps.gains.max_angle = deg2rad(15.0);
  return o;
}

TEST(HarmonicBalance, AFreeWingsFeedbackFlapsCycleSatisfiesEquation15) {
  const SimulationOptions o = free_feedback(-0.3);
  CoupledSimulation sim(o);
  ASSERT_EQ(sim.run(), RunStatus::finished);
  const RunSummary s = sim.summary();
  ASSERT_TRUE(s.harmonic_balance_cycle && s.harmonic_balance_cycle->converged);
  const FreeCycle& c = *s.harmonic_balance_cycle;
  const double A = c.amplitude, w = c.frequency, lambda = c.damping;
  const std::complex<double> G = o.flaps.gains.response(w);
  const WingFlapProperties p = o.flap_mass();
  const RollHistory& h = sim.history();
  ASSERT_TRUE(h.has_flaps());
  ASSERT_GT(h.size(), 20u);
  // First harmonics over the period (the samples t = 0 .. T, the last one dropped).
  double r_sin = 0.0, r_cos = 0.0, a_sin = 0.0, f_worst = 0.0;
  const size_t n = h.size() - 1;
  for (size_t m = 0; m < n; ++m) {
    const double t = h.t[m];
    const FlapMotion f{h.flap[m], h.flap_rate[m], h.flap_acc[m]};
    const double acc = wing_flap_acceleration(p, FlapModel::linear, lambda, 0.0, h.theta[m],
                                              h.rate[m], h.cr[m], f);
    r_sin += (h.acceleration[m] - acc) * std::sin(w * t);
    r_cos += (h.acceleration[m] - acc) * std::cos(w * t);
    a_sin += h.acceleration[m] * std::sin(w * t);
    const double law = A * (G.real() * std::sin(w * t) + G.imag() * std::cos(w * t));
    f_worst = std::max(f_worst, std::abs(h.flap[m] - law));
  }
  const double residual = std::hypot(r_sin, r_cos) / std::abs(a_sin);
  // Without the flaps' inertial reaction in the balance the same cycle would miss Eq. 15
  // by the reaction's share: the check above can tell.
  const double reaction =
      std::abs(p.coupling() * w * w * std::abs(G) * A) / (p.composite_inertia() * w * w * A);
  std::printf(
      "feedback flaps, 10-degree cycle: w %.5f, lambda %.5f, flap %.3f deg (|G| %.4f, phase "
      "%.2f deg), Eq. 15's first-harmonic residual %.2e of theta'' (the flaps' reaction %.2e)\n",
      w, lambda, rad2deg(std::abs(G) * A), std::abs(G), rad2deg(std::arg(G)), residual, reaction);
  EXPECT_LT(residual, 1e-4);
  EXPECT_LT(f_worst, 1e-12);
  EXPECT_NEAR(*s.flap_max_deg, rad2deg(std::abs(G) * A), 1e-9);
  EXPECT_GT(reaction, 100.0 * 1e-4);

  // Zero gains: the flaps stay still, and the cycle is the flapless one.
  SimulationOptions still = free_feedback(0.0), none = free_feedback(0.0);
  none.flaps = FlapOptions{};
  CoupledSimulation a(still), b(none);
  ASSERT_EQ(a.run(), RunStatus::finished);
  ASSERT_EQ(b.run(), RunStatus::finished);
  const FreeCycle ca = *a.summary().harmonic_balance_cycle,
                  cb = *b.summary().harmonic_balance_cycle;
  EXPECT_NEAR(ca.frequency, cb.frequency, 1e-9 * cb.frequency);
  EXPECT_NEAR(ca.damping, cb.damping, 1e-9 * std::abs(cb.damping));
  // The rate feedback changes the sustaining damping.
  EXPECT_GT(std::abs(lambda - cb.damping), 1e-3 * std::abs(cb.damping));

  // The angle limit clipping the command (1 deg against the law's 4-5): the flaps follow
  // the clipped law's periodic response, within the limit, and the cycle still satisfies
  // Eq. 15 at the first harmonic (the flaps' reaction now the clipped law's first
  // harmonic), with a damping between the free flaps' and the still ones'.
  // A limited law's cycle: its flaps are the law's periodic response at every sample;
  // Eq. 15's first-harmonic residual, and the flaps' largest angle and rate.
  struct Limited {
    FreeCycle cycle;
    double residual = 0.0, angle = 0.0, rate = 0.0;
  };
  auto limited_cycle = [&](const SimulationOptions& lo) {
    CoupledSimulation run(lo);
    EXPECT_EQ(run.run(), RunStatus::finished);
    Limited r{run.summary().harmonic_balance_cycle.value()};
    const double wl = r.cycle.frequency;
    const auto Fn = lo.flaps.gains.periodic_response(r.cycle.amplitude, wl, 127);
    const RollHistory& hh = run.history();
    double rs = 0.0, rc = 0.0, as = 0.0;
    for (size_t m = 0; m + 1 < hh.size(); ++m) {
      const double t = hh.t[m];
      EXPECT_NEAR(hh.flap[m], periodic_flap(Fn, wl, t).angle, 1e-12);
      r.angle = std::max(r.angle, std::abs(hh.flap[m]));
      r.rate = std::max(r.rate, std::abs(hh.flap_rate[m]));
      const FlapMotion f{hh.flap[m], hh.flap_rate[m], hh.flap_acc[m]};
      const double acc = wing_flap_acceleration(p, FlapModel::linear, r.cycle.damping, 0.0,
                                                hh.theta[m], hh.rate[m], hh.cr[m], f);
      rs += (hh.acceleration[m] - acc) * std::sin(wl * t);
      rc += (hh.acceleration[m] - acc) * std::cos(wl * t);
      as += hh.acceleration[m] * std::sin(wl * t);
    }
    r.residual = std::hypot(rs, rc) / std::abs(as);
    return r;
  };
  SimulationOptions tight = free_feedback(-0.3);
  tight.flaps.gains.max_angle = deg2rad(1.0);
  const Limited clipped = limited_cycle(tight);
  const FreeCycle& cc = clipped.cycle;
  const double peak = clipped.angle, clipped_residual = clipped.residual;
  std::printf(
      "clipped at 1 deg: w %.5f, lambda %.5f (free %.5f, still %.5f), flap peak %.3f deg, "
      "Eq. 15's first-harmonic residual %.2e\n",
      cc.frequency, cc.damping, lambda, cb.damping, rad2deg(peak), clipped_residual);
  EXPECT_LT(clipped_residual, 1e-4);
  EXPECT_LE(peak, deg2rad(1.0) * (1.0 + 1e-3));
  EXPECT_GT(peak, deg2rad(0.9));
  EXPECT_GT(std::abs(cc.damping - cb.damping), 1e-3 * std::abs(cb.damping));
  EXPECT_LT(std::abs(cc.damping - cb.damping), std::abs(lambda - cb.damping));
  // The rate limit at half the free flaps' rate: the flaps follow the rate-limited law's
  // periodic response, slew no faster than the limit, and the cycle satisfies Eq. 15 at the
  // first harmonic.
  SimulationOptions slow = free_feedback(-0.3);
  slow.flaps.gains.max_rate = 0.5 * w * std::abs(G) * A;
  const Limited limited = limited_cycle(slow);
  const FreeCycle& cl = limited.cycle;
  const double rate_peak = limited.rate, limited_residual = limited.residual;
  std::printf(
      "rate-limited at %.3f deg per unit time: w %.5f, lambda %.5f, flap rate peak %.3f, Eq. "
      "15's first-harmonic residual %.2e\n",
      rad2deg(slow.flaps.gains.max_rate), cl.frequency, cl.damping, rad2deg(rate_peak),
      limited_residual);
  EXPECT_LT(limited_residual, 1e-4);
  EXPECT_LE(rate_peak, slow.flaps.gains.max_rate * 1.02);
  EXPECT_GT(rate_peak, slow.flaps.gains.max_rate * 0.98);
  // The limit changes the flaps' share of the damping (their size and their phase: a
  // rate-limited flap lags), away from both the free flaps' and the still ones'.
  EXPECT_GT(std::abs(cl.damping - cb.damping), 1e-3 * std::abs(cb.damping));
  EXPECT_GT(std::abs(cl.damping - lambda), 1e-3 * std::abs(lambda));
  // Bad input: an open-loop law, Eq. 14.
  SimulationOptions open = free_feedback(-0.3);
  open.flaps.feedback = false;
  open.flaps.law.amplitude = deg2rad(2.0);
  open.flaps.law.frequency = 2.0;
  EXPECT_EQ(input_error_key([&] { open.validate(); }), "flaps.law");
  SimulationOptions eq14 = free_feedback(-0.3);
  eq14.flaps.model = FlapModel::nonlinear;
  EXPECT_EQ(input_error_key([&] { eq14.validate(); }), "flaps.model");
}

}  // namespace
}  // namespace wr
