#include "fitting/reduced_ode.hpp"

#include <cvode/cvode.h>
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <stdexcept>

#include "core/types.hpp"

namespace wr::fitting {

void ReducedModel::validate() const {
  if (!(inertia > 0.0)) throw InputError("inertia", "must be positive");
  for (double v : a)
    if (!std::isfinite(v)) throw InputError("coefficients", "must be finite");
}

namespace {

// SUNDIALS setup calls return a flag; a negative one means the library could not
// set the solver up (memory, bad argument): a runtime error, not a user's.
void check(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string("SUNDIALS ") + call + " failed (flag " + std::to_string(flag) + ")");
}
template <class T>
T* check_ptr(T* p, const char* call) {
  if (!p) throw std::runtime_error(std::string("SUNDIALS ") + call + " returned no object");
  return p;
}

// SUNDIALS 6 objects with their owners.
struct Context {
  SUNContext ctx = nullptr;
  Context() {
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNDIALS context");
  }
  ~Context() { SUNContext_Free(&ctx); }
};

// Solver failures (a trajectory blowing up in finite time) are expected outcomes,
// reported through return flags; the libraries' own printing is silenced.
void quiet_cvode(int, const char*, const char*, char*, void*) {}
void quiet_kinsol(int, const char*, const char*, char*, void*) {}

int rhs(realtype, N_Vector y, N_Vector yd, void* data) {
  const auto* m = static_cast<const ReducedModel*>(data);
  const double th = NV_Ith_S(y, 0), om = NV_Ith_S(y, 1);
  NV_Ith_S(yd, 0) = om;
  NV_Ith_S(yd, 1) = m->acceleration(th, om);
  return 0;
}

int root_rate(realtype, N_Vector y, realtype* g, void*) {
  g[0] = NV_Ith_S(y, 1);
  return 0;
}

class Cvode {
 public:
  Cvode(const ReducedModel& m, double th0, double om0, const OdeOptions& o, bool roots) : m_(m) {
    y_ = check_ptr(N_VNew_Serial(2, c_.ctx), "N_VNew_Serial");
    NV_Ith_S(y_, 0) = th0;
    NV_Ith_S(y_, 1) = om0;
    mem_ = check_ptr(CVodeCreate(CV_BDF, c_.ctx), "CVodeCreate");
    check(CVodeSetErrHandlerFn(mem_, quiet_cvode, nullptr), "CVodeSetErrHandlerFn");
    check(CVodeInit(mem_, rhs, 0.0, y_), "CVodeInit");
    check(CVodeSStolerances(mem_, o.rtol, o.atol), "CVodeSStolerances");
    check(CVodeSetUserData(mem_, const_cast<ReducedModel*>(&m_)), "CVodeSetUserData");
    A_ = check_ptr(SUNDenseMatrix(2, 2, c_.ctx), "SUNDenseMatrix");
    ls_ = check_ptr(SUNLinSol_Dense(y_, A_, c_.ctx), "SUNLinSol_Dense");
    check(CVodeSetLinearSolver(mem_, ls_, A_), "CVodeSetLinearSolver");
    check(CVodeSetMaxNumSteps(mem_, 200000), "CVodeSetMaxNumSteps");
    if (roots) {
      check(CVodeRootInit(mem_, 1, root_rate), "CVodeRootInit");
      int dir = -1;  // th' going from + to -: a maximum of theta
      check(CVodeSetRootDirection(mem_, &dir), "CVodeSetRootDirection");
      check(CVodeSetNoInactiveRootWarn(mem_), "CVodeSetNoInactiveRootWarn");
    }
  }
  ~Cvode() {
    CVodeFree(&mem_);
    SUNLinSolFree(ls_);
    SUNMatDestroy(A_);
    N_VDestroy(y_);
  }
  // Returns the CVode flag; t is updated.
  int step_to(double tout, double& t) { return CVode(mem_, tout, y_, &t, CV_NORMAL); }
  double theta() const { return NV_Ith_S(y_, 0); }
  double rate() const { return NV_Ith_S(y_, 1); }

 private:
  Context c_;
  ReducedModel m_;
  N_Vector y_ = nullptr;
  void* mem_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
};

}  // namespace

namespace {

using StateRhs = std::function<void(double, const double*, double*)>;

int state_rhs(realtype t, N_Vector y, N_Vector yd, void* data) {
  (*static_cast<const StateRhs*>(data))(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd));
  return 0;
}

}  // namespace

StateTrajectory integrate_states(const StateRhs& f, std::vector<double> y0, double t_end, double dt_out,
                                 const OdeOptions& o) {
  const auto n = static_cast<sunindextype>(y0.size());
  // The solver's objects, freed in reverse order of making whatever happens.
  struct Owned {
    Context c;
    N_Vector y = nullptr;
    void* mem = nullptr;
    SUNMatrix A = nullptr;
    SUNLinearSolver ls = nullptr;
    ~Owned() {
      if (mem) CVodeFree(&mem);
      if (ls) SUNLinSolFree(ls);
      if (A) SUNMatDestroy(A);
      if (y) N_VDestroy(y);
    }
  } o_;
  o_.y = check_ptr(N_VNew_Serial(n, o_.c.ctx), "N_VNew_Serial");
  N_Vector y = o_.y;
  for (sunindextype i = 0; i < n; ++i) NV_Ith_S(y, i) = y0[static_cast<size_t>(i)];
  o_.mem = check_ptr(CVodeCreate(CV_BDF, o_.c.ctx), "CVodeCreate");
  o_.A = check_ptr(SUNDenseMatrix(n, n, o_.c.ctx), "SUNDenseMatrix");
  o_.ls = check_ptr(SUNLinSol_Dense(y, o_.A, o_.c.ctx), "SUNLinSol_Dense");
  void* mem = o_.mem;
  StateTrajectory tr;
  check(CVodeSetErrHandlerFn(mem, quiet_cvode, nullptr), "CVodeSetErrHandlerFn");
  check(CVodeInit(mem, state_rhs, 0.0, y), "CVodeInit");
  check(CVodeSStolerances(mem, o.rtol, o.atol), "CVodeSStolerances");
  check(CVodeSetUserData(mem, const_cast<StateRhs*>(&f)), "CVodeSetUserData");
  check(CVodeSetLinearSolver(mem, o_.ls, o_.A), "CVodeSetLinearSolver");
  check(CVodeSetMaxNumSteps(mem, 200000), "CVodeSetMaxNumSteps");
  tr.t.push_back(0.0);
  tr.y.push_back(y0);
  const int steps = static_cast<int>(std::ceil(t_end / dt_out - 1e-9));
  for (int s = 1; s <= steps; ++s) {
    double t = 0.0;
    if (CVode(mem, std::min(t_end, s * dt_out), y, &t, CV_NORMAL) < 0) {
      tr.diverged = true;
      break;
    }
    tr.t.push_back(t);
    tr.y.emplace_back(N_VGetArrayPointer(y), N_VGetArrayPointer(y) + n);
    if (std::abs(NV_Ith_S(y, 0)) > o.divergence_bound) {
      tr.diverged = true;
      break;
    }
  }
  return tr;
}

Trajectory integrate(const ReducedModel& m, double th0, double om0, double t_end, double dt_out,
                     const OdeOptions& o) {
  Trajectory tr;
  Cvode cv(m, th0, om0, o, false);
  tr.t.push_back(0.0);
  tr.theta.push_back(th0);
  tr.rate.push_back(om0);
  const int n = static_cast<int>(std::ceil(t_end / dt_out - 1e-9));
  for (int s = 1; s <= n; ++s) {
    double t = 0.0;
    if (cv.step_to(std::min(t_end, s * dt_out), t) < 0) {
      tr.diverged = true;
      break;
    }
    tr.t.push_back(t);
    tr.theta.push_back(cv.theta());
    tr.rate.push_back(cv.rate());
    if (std::abs(cv.theta()) > o.divergence_bound) {
      tr.diverged = true;
      break;
    }
  }
  return tr;
}

bool integrate_at(const ReducedModel& m, double th0, double om0, const std::vector<double>& times,
                  std::vector<double>& theta, const OdeOptions& o) {
  theta.assign(times.size(), std::nan(""));
  if (times.empty()) return true;
  Cvode cv(m, th0, om0, o, false);
  theta[0] = th0;
  const double t0 = times[0];
  for (size_t i = 1; i < times.size(); ++i) {
    double t = 0.0;
    if (cv.step_to(times[i] - t0, t) < 0 || std::abs(cv.theta()) > o.divergence_bound) return false;
    theta[i] = cv.theta();
  }
  return true;
}

std::vector<Return> poincare_returns(const ReducedModel& m, double A0, int returns, const OdeOptions& o) {
  std::vector<Return> out;
  Cvode cv(m, A0, 0.0, o, true);
  double t = 0.0, horizon = 0.0;
  // Leave the section first (the start lies on it).
  while (static_cast<int>(out.size()) < returns) {
    horizon += 50.0;
    const int flag = cv.step_to(horizon, t);
    if (flag < 0) break;
    if (std::abs(cv.theta()) > o.divergence_bound) break;
    if (flag == CV_ROOT_RETURN) {
      if (t > 1e-9) out.push_back({t, cv.theta()});
      horizon = t;
      continue;
    }
    if (horizon > 1e5) break;  // no return: not oscillating
  }
  return out;
}

std::vector<LimitCycleOrbit> find_limit_cycles(const ReducedModel& m, double a_min, double a_max, int scan,
                                               const OdeOptions& o) {
  auto g = [&](double A, double* period) {
    const auto r = poincare_returns(m, A, 1, o);
    if (r.empty()) return std::nan("");
    if (period) *period = r[0].t;
    return r[0].theta - A;
  };
  std::vector<LimitCycleOrbit> out;
  double Aprev = a_min, gprev = g(a_min, nullptr);
  for (int s = 1; s <= scan; ++s) {
    const double A = a_min * std::pow(a_max / a_min, static_cast<double>(s) / scan);
    const double gA = g(A, nullptr);
    if (std::isfinite(gprev) && std::isfinite(gA) && (gprev > 0) != (gA > 0)) {
      double lo = Aprev, hi = A, glo = gprev;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi), gm = g(mid, nullptr);
        if (!std::isfinite(gm)) break;
        if ((gm > 0) == (glo > 0)) {
          lo = mid;
          glo = gm;
        } else {
          hi = mid;
        }
      }
      const double Ac = 0.5 * (lo + hi);
      double per = 0.0;
      g(Ac, &per);
      const double h = 1e-4 * Ac;
      const double mult = 1.0 + (g(Ac + h, nullptr) - g(Ac - h, nullptr)) / (2 * h);
      out.push_back({Ac, per, std::abs(mult) < 1.0, mult});
    }
    Aprev = A;
    gprev = gA;
  }
  return out;
}

namespace {
struct KinData {
  const ReducedModel* m;
};
int kin_f(N_Vector u, N_Vector f, void* data) {
  const auto* d = static_cast<KinData*>(data);
  NV_Ith_S(f, 0) = d->m->acceleration(NV_Ith_S(u, 0), 0.0);
  return 0;
}
}  // namespace

std::vector<Equilibrium> find_equilibria(const ReducedModel& m, double range, int starts) {
  std::vector<Equilibrium> out;
  Context c;
  for (int s = 0; s < starts; ++s) {
    const double guess = -range + 2.0 * range * s / (starts - 1);
    N_Vector u = check_ptr(N_VNew_Serial(1, c.ctx), "N_VNew_Serial"),
             scale = check_ptr(N_VNew_Serial(1, c.ctx), "N_VNew_Serial");
    NV_Ith_S(u, 0) = guess;
    NV_Ith_S(scale, 0) = 1.0;
    void* kmem = check_ptr(KINCreate(c.ctx), "KINCreate");
    check(KINSetErrHandlerFn(kmem, quiet_kinsol, nullptr), "KINSetErrHandlerFn");
    KinData data{&m};
    check(KINInit(kmem, kin_f, u), "KINInit");
    check(KINSetUserData(kmem, &data), "KINSetUserData");
    SUNMatrix J = check_ptr(SUNDenseMatrix(1, 1, c.ctx), "SUNDenseMatrix");
    SUNLinearSolver LS = check_ptr(SUNLinSol_Dense(u, J, c.ctx), "SUNLinSol_Dense");
    check(KINSetLinearSolver(kmem, LS, J), "KINSetLinearSolver");
    check(KINSetFuncNormTol(kmem, 1e-13), "KINSetFuncNormTol");
    check(KINSetScaledStepTol(kmem, 1e-15), "KINSetScaledStepTol");
    check(KINSetNumMaxIters(kmem, 100), "KINSetNumMaxIters");
    check(KINSetPrintLevel(kmem, 0), "KINSetPrintLevel");
    const int flag = KINSol(kmem, u, KIN_LINESEARCH, scale, scale);
    const double th = NV_Ith_S(u, 0);
    KINFree(&kmem);
    SUNLinSolFree(LS);
    SUNMatDestroy(J);
    N_VDestroy(u);
    N_VDestroy(scale);
    if (flag < 0 || !std::isfinite(th) || std::abs(th) > 2.0 * range) continue;
    if (std::abs(m.acceleration(th, 0.0)) > 1e-9) continue;
    bool dup = false;
    for (const auto& e : out) dup = dup || std::abs(e.theta - th) < 1e-7 * std::max(1.0, std::abs(th));
    if (dup) continue;
    // Jacobian of (th, om) -> (om, acc) by central differences.
    const double h = 1e-6;
    const double a = (m.acceleration(th + h, 0) - m.acceleration(th - h, 0)) / (2 * h);
    const double b = (m.acceleration(th, h) - m.acceleration(th, -h)) / (2 * h);
    // eigenvalues of [[0, 1], [a, b]]: l^2 - b l - a = 0
    const std::complex<double> disc = std::sqrt(std::complex<double>(b * b + 4 * a, 0.0));
    const std::complex<double> l1 = 0.5 * (b + disc), l2 = 0.5 * (b - disc);
    Equilibrium e{th, {l1.real(), l2.real()}, {l1.imag(), l2.imag()}, ""};
    const double tol = 1e-9 * (std::abs(a) + std::abs(b) + 1e-30);
    if (l1.real() * l2.real() < 0 && std::abs(l1.imag()) <= tol) e.type = "saddle";
    else if (std::abs(l1.imag()) > tol) e.type = std::abs(b) <= tol ? "centre" : (b < 0 ? "stable focus" : "unstable focus");
    else e.type = l1.real() < 0 && l2.real() < 0 ? "stable node" : "unstable node";
    out.push_back(e);
  }
  std::sort(out.begin(), out.end(), [](const Equilibrium& x, const Equilibrium& y) { return x.theta < y.theta; });
  return out;
}

}  // namespace wr::fitting
