// Harmonic balance (time-spectral) solution of a periodic flow: the flow at N = 2K+1
// instances t_n = n T / N of one period T = 2 pi / omega of a prescribed periodic
// motion, solved together.  At each instance the time derivative is the spectral one,
//   dQ/dt (t_n) = sum_m D_nm Q_m,   D_nm = (omega / 2) (-1)^(n-m) / sin(pi (n-m) / N),
// exact for every harmonic up to K, so each instance drives R(Q_n) + V sum_m D_nm Q_m
// to zero in pseudo-time.  The implicit operator keeps the source: each iteration
// solves  [a I + V D] a^-1 [a I + A_n] dQ_n = -(R_n + V sum_m D_nm Q_m),  the first
// factor exactly per cell (diagonal in the harmonics, D's eigenvalues i k omega, so
// a division per harmonic), the second the flow's own factored operator per instance
// (a = the largest V / dtau of the instances).  With the source explicit a mode of D
// grows in pseudo-time at any CFL (i k omega is imaginary); with it in the operator
// the iteration is stable at a quarter of the steady CFL, with dtau K omega <= 1/2.
// Each instance has its own frame state (angle, rate); a rigid grid is fixed in the
// body frame, so its geometric conservation law is the steady one.  A deforming grid
// (the flaps) has its own points at each instance, moving with the spectral derivative
// of the displacements, and the time derivative in the form V dQ/dt + Q dV/dt with dV/dt
// the sum of the faces' grid fluxes, which keeps a uniform flow uniform (the GCL).
// Held half-wave symmetric (solver.impose_symmetry), N = 2K + 2 instances, the second
// half the mirror images of the first (Q(t + T/2) = mirror(Q(t)), exact at an even N;
// a deforming grid's second half the mirror images of the first half's grids):
// K + 1 solved, D the even-N operator (cot in place of 1/sin).
// docs/theory.md "Harmonic balance".
#pragma once

#include <Eigen/Dense>
#include <atomic>
#include <complex>
#include <functional>
#include <memory>
#include <vector>

#include "core/flow/solver.hpp"

namespace wr {

struct HarmonicBalanceOptions {
  int harmonics = 2;           // K: 2K + 1 instances
  int max_iters = 5000;        // pseudo-time iterations (all instances at once)
  double residual_drop = 6.0;  // orders of the largest instance residual
  double cfl = 0.0;            // 0: a quarter of the solver's CFL (5 for the central scheme)
  int cfl_ramp = 50;           // iterations of a geometric CFL ramp from 1
  int anderson = 0;            // depth of the Anderson acceleration after the ramp (0: none)
  bool warm_start = true;      // a free cycle's flow solves after the first start from the last
  /// > 0: converged when the largest instance residual falls to this (a warm start's
  /// absolute goal, the cold solve's end) instead of residual_drop orders below its first.
  double residual_target = 0.0;
  /// Tests of the breakdown path (no study key): >= 0 takes the Anderson combination that
  /// iteration `anderson_fault_at` loads as not physical, as a combination past zero
  /// pressure would be.
  int anderson_fault_at = -1;
  /// Throws InputError naming the key.
  void validate() const;
};

/// The spectral time-derivative matrix of `instances` equally spaced instances of the
/// period 2 pi / omega (odd: exact to harmonic (N - 1) / 2; even: to N / 2 - 1, the
/// Nyquist harmonic a cosine whose derivative at the instances is zero).
Eigen::MatrixXd spectral_derivative(int instances, double omega);

/// The periodic samples f_n at the instances t_n = n T / N evaluated at t by their
/// trigonometric interpolant (exact for harmonics up to (N - 1) / 2; an even N adds the
/// Nyquist harmonic N / 2 as a cosine).
double trigonometric_interpolate(const std::vector<double>& f, double omega, double t);

struct HarmonicBalanceReport {
  int iterations = 0;
  double residual_first = 0.0, residual_last = 0.0;
  double drop() const;
  std::vector<double> history;  // the largest instance residual at each iteration
  /// Anderson acceleration ended early (a combination not finite or not physical), the
  /// plain iteration finishing from the last image: 0 or 1.
  int anderson_breakdowns = 0;
};

class HarmonicBalance {
 public:
  /// The instances of `motion` (a RollState at each time, periodic in 2 pi / omega),
  /// each a solver on `grid` started from `start`'s field.  `deform` (may be empty: a
  /// rigid grid) gives a deforming grid's points at each time (the flaps); each instance
  /// takes its own, moving with the spectral derivative of the instances' displacements
  /// (FlowSolver::set_instance_motion, the GCL kept).
  HarmonicBalance(const Grid& grid, const FlowConditions& flow, const SolverOptions& solver,
                  const FlowSolver& start, std::function<RollState(double)> motion, double omega,
                  const HarmonicBalanceOptions& options,
                  const std::function<std::vector<Vec3>(double)>& deform = {});

  /// Iterates to options.residual_drop or max_iters; `progress` gets (iteration, residual).
  /// Throws DivergenceError when an instance leaves the physical states.
  /// With solver.impose_symmetry (a mirror-symmetric wing and motion: theta(t + T/2) =
  /// -theta(t); a deforming grid's second half of instances takes the mirror images of
  /// the first half's points, whatever `deform` gives there) the periodic flow is half-wave symmetric by
  /// construction, Q(t + T/2) = mirror(Q(t)): only the first half of the instances is
  /// iterated, the second half their mirror images.  The symmetric periodic branch,
  /// stable or not, and no antisymmetric mean to drift where its mode is nearly neutral.
  /// `stop` (may be null) ends the iteration early, with *interrupted set.
  HarmonicBalanceReport solve(const std::function<void(int, double)>& progress = {},
                              const std::atomic<bool>* stop = nullptr, bool* interrupted = nullptr);

  /// Starts every instance from `previous`'s instance of the same phase (the same number
  /// of instances on the same grid): a continuation in amplitude or frequency.
  /// Throws std::invalid_argument when they do not fit.
  void start_from(const HarmonicBalance& previous);

  /// Every instance: 2K + 1, or 2K + 2 held half-wave symmetric.
  int instances() const { return static_cast<int>(solvers_.size()); }
  /// The instances iterated: all, or held half-wave symmetric the first K + 1 (the rest
  /// are their mirror images, set at the end of solve()).
  int solved_instances() const { return solved_; }
  static constexpr int kMaxInstances = 102;
  double time(int n) const { return times_[static_cast<size_t>(n)]; }
  RollState frame(int n) const { return frames_[static_cast<size_t>(n)]; }
  const FlowSolver& solver(int n) const { return *solvers_[static_cast<size_t>(n)]; }
  double omega() const { return omega_; }

 private:
  /// One pseudo-time iteration of every instance at `cfl`; the largest instance residual.
  double iterate(double cfl, int it);
  /// Half-wave symmetric: q_ of the second half from the first's (q_[m + N/2] the
  /// mirror image of q_[m]).
  void mirror_images();
  /// Half-wave symmetric: the second half's solvers given the mirror images of the first's.
  void set_mirror_instances();

  std::vector<std::unique_ptr<FlowSolver>> solvers_;
  std::vector<double> cs_, sn_;
  std::vector<std::vector<State>> q_;
  std::vector<State> source_;
  std::vector<double> times_;
  std::vector<RollState> frames_;
  Eigen::MatrixXd D_;
  bool half_wave_ = false;
  int solved_ = 0;  // the instances iterated: all, or (half-wave symmetric) the first half
  double omega_;
  HarmonicBalanceOptions options_;
};

}  // namespace wr

namespace wr {

/// The limit cycle of a free wing, I theta'' + lambda theta' + k theta = C_r, at a given
/// amplitude by harmonic balance of the roll's first harmonic: with theta = A sin(w t)
/// the moment's first harmonics c1 sin + c2 cos (A Cr_theta and A w Cr_thetadot of the
/// periodic flow forced at A and w) balance the roll when
///   (k - I w^2) A = c1  and  lambda w A = c2,
/// so w solves  I w^2 - k + Cr_theta(A, w) = 0  (a secant iteration from `w0`), and
/// lambda = Cr_thetadot(A, w).  `derivatives(A, w)` returns (Cr_theta, Cr_thetadot).
/// The roll's higher harmonics are left out (the inertia filters them: the moment's
/// n-th harmonic moves theta by 1 / (n^2 - 1) of its share).
struct FreeCycle {
  bool converged = false;
  /// The roll's higher harmonics to first order (roll_harmonics): the peak amplitude
  /// (max - min) / 2 of theta with them, and the amplitude of each (n = 0, 1 are zero).
  double peak_amplitude = 0.0, theta_max = 0.0, theta_min = 0.0;
  std::vector<double> harmonic_amplitudes;
  std::vector<double> harmonic_cos, harmonic_sin;  // theta_n = cos_n cos(n w t) + sin_n sin(n w t)
  double amplitude = 0.0, frequency = 0.0, damping = 0.0;  // rad, rad per unit time, lambda
  double Cr_theta = 0.0, Cr_thetadot = 0.0;
  int evaluations = 0;
  std::vector<double> frequencies;  // the iterates
  std::vector<double> amplitudes;   // the iterates' amplitudes (rad)
};
FreeCycle free_cycle_at_amplitude(
    const std::function<std::pair<double, double>(double, double)>& derivatives, double inertia,
    double stiffness, double amplitude, double w0, double tolerance = 1e-5,
    int max_evaluations = 12);

/// The roll's higher harmonics of a free cycle theta = A sin(w t) to first order: each
/// harmonic n = 2..K of the moment at the instances (`moment`, N = 2K + 1 samples of one
/// period) drives the roll through its own transfer function,
///   theta_n = C_n / (k - I n^2 w^2 + i lambda n w),
/// the flow's response to theta_n itself left out (second order: theta_n is a few per
/// cent of A).  A half-wave-symmetric cycle (a mirror-symmetric wing and flow:
/// C_r(t + T/2) = -C_r(t)) has no even harmonics, so with `odd_only` the even ones, which
/// are then the aliases of odd harmonics above K (n = N - m), are left out.  With
/// `flap` (feedback flaps' harmonics, theta21 = sum Im(F_n e^{i n w t})) each harmonic's
/// moment gains the flaps' inertial reaction of Eq. 15, coupling (n w)^2 theta21_n.
/// Fills cycle's harmonic_* and peak_amplitude.
void add_roll_harmonics(FreeCycle& cycle, const std::vector<double>& moment, double inertia,
                        double damping, double stiffness, bool odd_only = false,
                        const std::vector<std::complex<double>>* flap = nullptr,
                        double coupling = 0.0);

/// theta, its rate and acceleration at t of the cycle: A sin(w t) and its harmonics.
RollState cycle_roll(const FreeCycle& cycle, double t, double* acceleration = nullptr);

/// What free_cycle_at_damping throws when its iteration's amplitude falls to zero: the
/// damping sought lies above the small-amplitude onset value, so the upright wing is
/// stable and has no cycle near the start (an InputError naming dynamics.damping, so a
/// run still ends on it in one line; the tuner scores it as the wing at rest).
class NoLimitCycle : public InputError {
 public:
  using InputError::InputError;
};

/// The limit cycle of a free wing of a given bearing damping lambda (amplitude and
/// frequency unknown): the same first-harmonic balance,
///   F1 = I w^2 - k + Cr_theta(A, w) = 0,   F2 = Cr_thetadot(A, w) - lambda = 0,
/// solved for (A, w) by Broyden's method from (A0, w0), its first Jacobian by forward
/// differences (2 extra flow solves), so that every flow solve after the first three
/// moves both unknowns.  A start frequency 5 % off or more is first corrected at A0 (a
/// secant on F1 in w; its last two solves give the Jacobian's w column).  Converged when
/// the step is below `tolerance` relative in w, and in A below it or below 0.01 deg.
/// Throws InputError (naming dynamics.damping) when the amplitude grows past 90 deg or
/// the iteration has not converged in max_evaluations, and NoLimitCycle when the
/// amplitude falls to zero: a damping above the small-amplitude onset value has no cycle.
FreeCycle free_cycle_at_damping(
    const std::function<std::pair<double, double>(double, double)>& derivatives, double inertia,
    double stiffness, double damping, double A0, double w0, double tolerance = 1e-4,
    int max_evaluations = 16);

}  // namespace wr
