// Standard results the solver is verified against.  Pure functions, no I/O.
#pragma once

namespace wr::theory {

/// Oblique shock: flow deflection (rad) for shock angle beta (rad) at Mach M.
double oblique_shock_deflection(double mach, double beta, double gamma);

/// Taylor-Maccoll solution for a circular cone at zero incidence.
struct ConeSolution {
  double shock_angle = 0.0;   // rad
  double surface_cp = 0.0;    // (p_c - p_inf) / (rho_inf V^2 / 2)
  double surface_mach = 0.0;
  bool ok = false;            // false: attached conical shock not found (detached)
};
/// Shoots on the shock angle: integrates the Taylor-Maccoll ODE from the shock
/// (oblique-shock state) inward to where the polar velocity vanishes (the cone),
/// bisecting on the shock angle until that is the given half-angle.
ConeSolution taylor_maccoll(double mach, double cone_half_angle, double gamma = 1.4);

/// Linear supersonic theory, flat delta wing with subsonic leading edges
/// (Stewart 1946): dC_L/dalpha = 2 pi tan(eps) / E(k'), k' = sqrt(1 - (beta tan eps)^2).
/// eps: semi-apex angle (rad).  Returns NaN for supersonic leading edges.
double delta_wing_lift_slope(double mach, double semi_apex_angle);

/// Polhamus suction analogy with slender-wing constants: Kp sin a cos^2 a + Kv sin^2 a cos a
/// as a normal-force coefficient  C_N = Kp sin a cos a + Kv sin^2 a  (Kp = pi AR / 2, Kv = pi).
double polhamus_normal_force(double alpha, double aspect_ratio);

}  // namespace wr::theory
