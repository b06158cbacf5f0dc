// The characteristic decomposition of the generalised Euler flux Jacobian
//
//   dF/dQ (q, S, sg) = T diag(lambda) T^-1,
//   lambda = (U, U, U, U + c|S|, U - c|S|),  U = u . S - sg,
//
// for the diagonal form of the factorisation (Pulliam and Chaussee).  T^-1 goes
// through the primitive increments (d rho, du, dp): an entropy-vorticity vector
// v = n (d rho - dp / c^2) + rho n x du (its normal part the entropy wave, its
// tangential part the two shear waves, no tangent basis to choose) and the two
// acoustic waves dp / (rho c) +- n . du; T undoes it.  The eigenvectors depend on
// the unit normal n = S / |S| only; the grid flux sg and |S| enter lambda alone.
// Scalar code on doubles, so that loops over a line of cells vectorise.
#pragma once

#include <cmath>

namespace wr::characteristics {

/// What the transforms need of a cell: density, velocity, sound speed, and the
/// unit normal of the direction.
struct Frame {
  double rho, u, v, w, c, nx, ny, nz;
};

/// w = T^-1 r (r a conservative increment, w characteristic).  r and w may alias.
inline void to_characteristic(const Frame& f, double g1, const double r[5], double w[5]) {
  const double drho = r[0];
  const double du = (r[1] - f.u * r[0]) / f.rho, dv = (r[2] - f.v * r[0]) / f.rho, dw = (r[3] - f.w * r[0]) / f.rho;
  const double q2 = f.u * f.u + f.v * f.v + f.w * f.w;
  const double dp = g1 * (r[4] - f.u * r[1] - f.v * r[2] - f.w * r[3] + 0.5 * q2 * r[0]);
  const double s = drho - dp / (f.c * f.c);
  const double un = f.nx * du + f.ny * dv + f.nz * dw;
  const double pa = dp / (f.rho * f.c);
  w[0] = f.nx * s + f.rho * (f.ny * dw - f.nz * dv);
  w[1] = f.ny * s + f.rho * (f.nz * du - f.nx * dw);
  w[2] = f.nz * s + f.rho * (f.nx * dv - f.ny * du);
  w[3] = pa + un;
  w[4] = pa - un;
}

/// r = T w.  w and r may alias.
inline void from_characteristic(const Frame& f, double g1, const double w[5], double r[5]) {
  const double un = 0.5 * (w[3] - w[4]);
  const double dp = 0.5 * f.rho * f.c * (w[3] + w[4]);
  const double s = f.nx * w[0] + f.ny * w[1] + f.nz * w[2];
  const double drho = s + dp / (f.c * f.c);
  // du = n un - (n x v) / rho
  const double ir = 1.0 / f.rho;
  const double du = f.nx * un - ir * (f.ny * w[2] - f.nz * w[1]);
  const double dv = f.ny * un - ir * (f.nz * w[0] - f.nx * w[2]);
  const double dw = f.nz * un - ir * (f.nx * w[1] - f.ny * w[0]);
  const double q2 = f.u * f.u + f.v * f.v + f.w * f.w;
  r[0] = drho;
  r[1] = f.u * drho + f.rho * du;
  r[2] = f.v * drho + f.rho * dv;
  r[3] = f.w * drho + f.rho * dw;
  r[4] = 0.5 * q2 * drho + f.rho * (f.u * du + f.v * dv + f.w * dw) + dp / g1;
}

}  // namespace wr::characteristics
