// Perfect-gas Euler physics: the only part of the project tied to the equations
// of state and the inviscid flux.  Non-dimensional: rho_inf = 1, a_inf = 1.
//
// The conserved state holds the inertial velocity expressed in body axes.  A
// face is described by its area vector S (magnitude = area, direction = unit
// normal) and its grid flux sg = integral of v_grid . n over the face, so the
// relative volume flux through the face is  u . S - sg.
#pragma once

#include <cmath>

#include "core/types.hpp"

namespace wr::gas {

inline Vec3 velocity(const State& q) { return q.segment<3>(1) / q[0]; }

inline double pressure(const State& q, double gamma) {
  const double ke = 0.5 * q.segment<3>(1).squaredNorm() / q[0];
  return (gamma - 1.0) * (q[4] - ke);
}

/// The entropy function p / rho^gamma.
inline double entropy(const State& q, double gamma) {
  return pressure(q, gamma) / std::pow(q[0], gamma);
}

inline double sound_speed(const State& q, double gamma) {
  return std::sqrt(gamma * pressure(q, gamma) / q[0]);
}

inline State conservative(double rho, const Vec3& u, double p, double gamma) {
  State q;
  q[0] = rho;
  q.segment<3>(1) = rho * u;
  q[4] = p / (gamma - 1.0) + 0.5 * rho * u.squaredNorm();
  return q;
}

/// Inviscid flux through a (possibly moving) face.
inline State flux(const State& q, const Vec3& S, double sg, double gamma) {
  const double rho = q[0];
  const Vec3 u = q.segment<3>(1) / rho;
  const double p = pressure(q, gamma);
  const double Un = u.dot(S);
  const double Ur = Un - sg;
  State f = q * Ur;
  f.segment<3>(1) += p * S;
  f[4] += p * Un;
  return f;
}

/// dF/dQ of flux(q, S, sg): the generalised Euler Jacobian minus sg I.
inline Block flux_jacobian(const State& q, const Vec3& S, double sg, double gamma) {
  const double rho = q[0];
  const Vec3 u = q.segment<3>(1) / rho;
  const double g1 = gamma - 1.0;
  const double theta = u.dot(S);
  const double phi2 = 0.5 * g1 * u.squaredNorm();
  const double H = (q[4] + pressure(q, gamma)) / rho;
  Block A;
  A(0, 0) = 0.0;
  for (int a = 0; a < 3; ++a) A(0, 1 + a) = S[a];
  A(0, 4) = 0.0;
  for (int r = 0; r < 3; ++r) {
    A(1 + r, 0) = S[r] * phi2 - u[r] * theta;
    for (int c = 0; c < 3; ++c) A(1 + r, 1 + c) = S[c] * u[r] - g1 * S[r] * u[c];
    A(1 + r, 1 + r) += theta;
    A(1 + r, 4) = g1 * S[r];
  }
  A(4, 0) = theta * (phi2 - H);
  for (int c = 0; c < 3; ++c) A(4, 1 + c) = S[c] * H - g1 * u[c] * theta;
  A(4, 4) = gamma * theta;
  A.diagonal().array() -= sg;
  return A;
}

/// Largest wave speed through the face times its area: |u.S - sg| + c |S|.
inline double spectral_radius(const State& q, const Vec3& S, double sg, double gamma) {
  const Vec3 u = q.segment<3>(1) / q[0];
  return std::abs(u.dot(S) - sg) + sound_speed(q, gamma) * S.norm();
}

/// d(0, p S, p sg)/dQ: the linearised slip-wall flux (only pressure acts).
inline Block wall_flux_jacobian(const State& q, const Vec3& S, double sg, double gamma) {
  const Vec3 u = q.segment<3>(1) / q[0];
  const double g1 = gamma - 1.0;
  Eigen::Matrix<double, 1, 5> dp;
  dp << 0.5 * g1 * u.squaredNorm(), -g1 * u[0], -g1 * u[1], -g1 * u[2], g1;
  Block J = Block::Zero();
  for (int r = 0; r < 3; ++r) J.row(1 + r) = S[r] * dp;
  J.row(4) = sg * dp;
  return J;
}

}  // namespace wr::gas
