// The characteristic decomposition of the generalised Euler flux Jacobian
//
//   dF/dQ (q, S, sg) = T diag(lambda) T^-1,
//   lambda = (U, U, U, U + c|S|, U - c|S|),  U = u . S - sg,
//
// for the diagonal form of the factorisation (Pulliam and Chaussee).  T^-1 goes
// through the primitive increments (d rho, du, dp): an entropy-vorticity vector
// v = n (d rho - dp / c^2) + rho n x du (its normal part the entropy wave, its
// tangential part the two shear waves, no tangent basis to choose) and the two
// acoustic waves dp / (rho c) +- n . du; T undoes it.  Both halves are also given
// alone (conservative <-> primitive, primitive <-> waves), so that successive
// transforms of one cell can stay in primitive increments.  The eigenvectors depend on
// the unit normal n = S / |S| only; the grid flux sg and |S| enter lambda alone.
// Scalar code on doubles passed one by one, so that a loop over lines of cells
// vectorises (GCC does not vectorise through the struct and the arrays).
#pragma once

namespace wr::characteristics {

/// The primitive increment (d rho, du, dv, dw, dp) of a conservative one, given
/// ir = 1 / rho.
inline void to_primitive(double ir, double u, double v, double w, double g1, double r0, double r1,
                         double r2, double r3, double r4, double& d0, double& d1, double& d2,
                         double& d3, double& d4) {
  d0 = r0;
  d1 = (r1 - u * r0) * ir, d2 = (r2 - v * r0) * ir, d3 = (r3 - w * r0) * ir;
  d4 = g1 * (r4 - u * r1 - v * r2 - w * r3 + 0.5 * (u * u + v * v + w * w) * r0);
}

/// The conservative increment of a primitive one (d rho, du, dv, dw, dp), given
/// ig1 = 1 / (gamma - 1).
inline void to_conservative(double rho, double u, double v, double w, double ig1, double d0,
                            double d1, double d2, double d3, double d4, double& r0, double& r1,
                            double& r2, double& r3, double& r4) {
  r0 = d0;
  r1 = u * d0 + rho * d1;
  r2 = v * d0 + rho * d2;
  r3 = w * d0 + rho * d3;
  r4 = 0.5 * (u * u + v * v + w * w) * d0 + rho * (u * d1 + v * d2 + w * d3) + d4 * ig1;
}

/// Waves of a primitive increment (d rho, du, dv, dw, dp), given ir = 1 / rho and
/// ic = 1 / c.
inline void primitive_to_waves(double rho, double ir, double ic, double nx, double ny, double nz,
                               double d0, double du, double dv, double dw, double dp, double& w0,
                               double& w1, double& w2, double& w3, double& w4) {
  const double s = d0 - dp * (ic * ic);
  const double un = nx * du + ny * dv + nz * dw;
  const double pa = dp * (ir * ic);
  w0 = nx * s + rho * (ny * dw - nz * dv);
  w1 = ny * s + rho * (nz * du - nx * dw);
  w2 = nz * s + rho * (nx * dv - ny * du);
  w3 = pa + un;
  w4 = pa - un;
}

/// The primitive increment (d rho, du, dv, dw, dp) of waves, given ir = 1 / rho and
/// ic = 1 / c.
inline void waves_to_primitive(double rho, double ir, double c, double ic, double nx, double ny,
                               double nz, double w0, double w1, double w2, double w3, double w4,
                               double& d0, double& du, double& dv, double& dw, double& dp) {
  const double un = 0.5 * (w3 - w4);
  dp = 0.5 * rho * c * (w3 + w4);
  const double s = nx * w0 + ny * w1 + nz * w2;
  d0 = s + dp * (ic * ic);
  // du = n un - (n x v) / rho
  du = nx * un - ir * (ny * w2 - nz * w1);
  dv = ny * un - ir * (nz * w0 - nx * w2);
  dw = nz * un - ir * (nx * w1 - ny * w0);
}

/// (w0..w4) = T^-1 (r0..r4): a conservative increment to waves, given the
/// reciprocals ir = 1 / rho and ic = 1 / c (no division here).
inline void to_waves(double rho, double ir, double u, double v, double w, double c, double ic,
                     double nx, double ny, double nz, double g1, double r0, double r1, double r2,
                     double r3, double r4, double& w0, double& w1, double& w2, double& w3,
                     double& w4) {
  double d0, d1, d2, d3, d4;
  (void)c;
  to_primitive(ir, u, v, w, g1, r0, r1, r2, r3, r4, d0, d1, d2, d3, d4);
  primitive_to_waves(rho, ir, ic, nx, ny, nz, d0, d1, d2, d3, d4, w0, w1, w2, w3, w4);
}

/// (r0..r4) = T (w0..w4): waves back to a conservative increment, given ir = 1 / rho,
/// ic = 1 / c and ig1 = 1 / (gamma - 1).
inline void from_waves(double rho, double ir, double u, double v, double w, double c, double ic,
                       double nx, double ny, double nz, double ig1, double w0, double w1, double w2,
                       double w3, double w4, double& r0, double& r1, double& r2, double& r3,
                       double& r4) {
  double d0, d1, d2, d3, d4;
  waves_to_primitive(rho, ir, c, ic, nx, ny, nz, w0, w1, w2, w3, w4, d0, d1, d2, d3, d4);
  to_conservative(rho, u, v, w, ig1, d0, d1, d2, d3, d4, r0, r1, r2, r3, r4);
}

/// (w0..w4) = T^-1 (r0..r4), the reciprocals formed here.
inline void to_waves(double rho, double u, double v, double w, double c, double nx, double ny,
                     double nz, double g1, double r0, double r1, double r2, double r3, double r4,
                     double& w0, double& w1, double& w2, double& w3, double& w4) {
  to_waves(rho, 1.0 / rho, u, v, w, c, 1.0 / c, nx, ny, nz, g1, r0, r1, r2, r3, r4, w0, w1, w2, w3,
           w4);
}

/// (r0..r4) = T (w0..w4), the reciprocals formed here.
inline void from_waves(double rho, double u, double v, double w, double c, double nx, double ny,
                       double nz, double g1, double w0, double w1, double w2, double w3, double w4,
                       double& r0, double& r1, double& r2, double& r3, double& r4) {
  from_waves(rho, 1.0 / rho, u, v, w, c, 1.0 / c, nx, ny, nz, 1.0 / g1, w0, w1, w2, w3, w4, r0, r1,
             r2, r3, r4);
}

}  // namespace wr::characteristics
