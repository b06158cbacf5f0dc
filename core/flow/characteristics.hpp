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
// Scalar code on numbers passed one by one (double; float for the sweeps in single
// precision, solver.sweep_precision), so that a loop over lines of cells vectorises
// (GCC does not vectorise through the struct and the arrays).
#pragma once

namespace wr::characteristics {

/// The primitive increment (d rho, du, dv, dw, dp) of a conservative one, given
/// ir = 1 / rho.
template <class Real>
inline void to_primitive(Real ir, Real u, Real v, Real w, Real g1, Real r0, Real r1, Real r2,
                         Real r3, Real r4, Real& d0, Real& d1, Real& d2, Real& d3, Real& d4) {
  d0 = r0;
  d1 = (r1 - u * r0) * ir, d2 = (r2 - v * r0) * ir, d3 = (r3 - w * r0) * ir;
  d4 = g1 * (r4 - u * r1 - v * r2 - w * r3 + Real(0.5) * (u * u + v * v + w * w) * r0);
}

/// The conservative increment of a primitive one (d rho, du, dv, dw, dp), given
/// ig1 = 1 / (gamma - 1).
template <class Real>
inline void to_conservative(Real rho, Real u, Real v, Real w, Real ig1, Real d0, Real d1, Real d2,
                            Real d3, Real d4, Real& r0, Real& r1, Real& r2, Real& r3, Real& r4) {
  r0 = d0;
  r1 = u * d0 + rho * d1;
  r2 = v * d0 + rho * d2;
  r3 = w * d0 + rho * d3;
  r4 = Real(0.5) * (u * u + v * v + w * w) * d0 + rho * (u * d1 + v * d2 + w * d3) + d4 * ig1;
}

/// Waves of a primitive increment (d rho, du, dv, dw, dp), given ir = 1 / rho and
/// ic = 1 / c.
template <class Real>
inline void primitive_to_waves(Real rho, Real ir, Real ic, Real nx, Real ny, Real nz, Real d0,
                               Real du, Real dv, Real dw, Real dp, Real& w0, Real& w1, Real& w2,
                               Real& w3, Real& w4) {
  const Real s = d0 - dp * (ic * ic);
  const Real un = nx * du + ny * dv + nz * dw;
  const Real pa = dp * (ir * ic);
  w0 = nx * s + rho * (ny * dw - nz * dv);
  w1 = ny * s + rho * (nz * du - nx * dw);
  w2 = nz * s + rho * (nx * dv - ny * du);
  w3 = pa + un;
  w4 = pa - un;
}

/// The primitive increment (d rho, du, dv, dw, dp) of waves, given ir = 1 / rho and
/// ic = 1 / c.
template <class Real>
inline void waves_to_primitive(Real rho, Real ir, Real c, Real ic, Real nx, Real ny, Real nz,
                               Real w0, Real w1, Real w2, Real w3, Real w4, Real& d0, Real& du,
                               Real& dv, Real& dw, Real& dp) {
  const Real un = Real(0.5) * (w3 - w4);
  dp = Real(0.5) * rho * c * (w3 + w4);
  const Real s = nx * w0 + ny * w1 + nz * w2;
  d0 = s + dp * (ic * ic);
  // du = n un - (n x v) / rho
  du = nx * un - ir * (ny * w2 - nz * w1);
  dv = ny * un - ir * (nz * w0 - nx * w2);
  dw = nz * un - ir * (nx * w1 - ny * w0);
}

/// (w0..w4) = T^-1 (r0..r4): a conservative increment to waves, given the
/// reciprocals ir = 1 / rho and ic = 1 / c (no division here).
template <class Real>
inline void to_waves(Real rho, Real ir, Real u, Real v, Real w, Real c, Real ic, Real nx, Real ny,
                     Real nz, Real g1, Real r0, Real r1, Real r2, Real r3, Real r4, Real& w0,
                     Real& w1, Real& w2, Real& w3, Real& w4) {
  Real d0, d1, d2, d3, d4;
  (void)c;
  to_primitive(ir, u, v, w, g1, r0, r1, r2, r3, r4, d0, d1, d2, d3, d4);
  primitive_to_waves(rho, ir, ic, nx, ny, nz, d0, d1, d2, d3, d4, w0, w1, w2, w3, w4);
}

/// (r0..r4) = T (w0..w4): waves back to a conservative increment, given ir = 1 / rho,
/// ic = 1 / c and ig1 = 1 / (gamma - 1).
template <class Real>
inline void from_waves(Real rho, Real ir, Real u, Real v, Real w, Real c, Real ic, Real nx, Real ny,
                       Real nz, Real ig1, Real w0, Real w1, Real w2, Real w3, Real w4, Real& r0,
                       Real& r1, Real& r2, Real& r3, Real& r4) {
  Real d0, d1, d2, d3, d4;
  waves_to_primitive(rho, ir, c, ic, nx, ny, nz, w0, w1, w2, w3, w4, d0, d1, d2, d3, d4);
  to_conservative(rho, u, v, w, ig1, d0, d1, d2, d3, d4, r0, r1, r2, r3, r4);
}

/// (w0..w4) = T^-1 (r0..r4), the reciprocals formed here.
template <class Real>
inline void to_waves(Real rho, Real u, Real v, Real w, Real c, Real nx, Real ny, Real nz, Real g1,
                     Real r0, Real r1, Real r2, Real r3, Real r4, Real& w0, Real& w1, Real& w2,
                     Real& w3, Real& w4) {
  to_waves(rho, Real(1) / rho, u, v, w, c, Real(1) / c, nx, ny, nz, g1, r0, r1, r2, r3, r4, w0, w1,
           w2, w3, w4);
}

/// (r0..r4) = T (w0..w4), the reciprocals formed here.
template <class Real>
inline void from_waves(Real rho, Real u, Real v, Real w, Real c, Real nx, Real ny, Real nz, Real g1,
                       Real w0, Real w1, Real w2, Real w3, Real w4, Real& r0, Real& r1, Real& r2,
                       Real& r3, Real& r4) {
  from_waves(rho, Real(1) / rho, u, v, w, c, Real(1) / c, nx, ny, nz, Real(1) / g1, w0, w1, w2, w3,
             w4, r0, r1, r2, r3, r4);
}

}  // namespace wr::characteristics
