#include "studies/study.hpp"

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace wr::study {

void MotionOptions::validate() const {
  if (kind == MotionKind::forced_roll) {
    if (!(std::abs(amplitude_deg) <= 90.0))
      throw InputError("motion.amplitude_deg", "must lie in [-90, 90], got " + std::to_string(amplitude_deg));
    if (!(frequency > 0.0 && frequency < 100.0))
      throw InputError("motion.frequency", "must lie in (0, 100), got " + std::to_string(frequency));
  }
  if (!(std::abs(roll_rate) < 10.0))
    throw InputError("motion.roll_rate", "must lie in (-10, 10), got " + std::to_string(roll_rate));
  if (!(std::abs(theta_deg) <= 180.0))
    throw InputError("motion.theta_deg", "must lie in [-180, 180], got " + std::to_string(theta_deg));
}

void DynamicsOptions::validate() const {
  roll.validate();
  if (coupling != "paper" && coupling != "subiterated")
    throw InputError("dynamics.coupling", "expected \"paper\" or \"subiterated\", got \"" + coupling + "\"");
  if (!(std::abs(theta0_deg) <= 90.0))
    throw InputError("dynamics.theta0_deg", "must lie in [-90, 90], got " + std::to_string(theta0_deg));
  if (!(std::abs(theta_dot0_deg) <= 1000.0))
    throw InputError("dynamics.theta_dot0_deg", "must lie in [-1000, 1000], got " + std::to_string(theta_dot0_deg));
}

RollState MotionOptions::at(double t, double* acc) const {
  RollState s;
  double a = 0.0;
  switch (kind) {
    case MotionKind::fixed:
      s.theta = deg2rad(theta_deg);
      break;
    case MotionKind::roll_rate:
      s.theta = deg2rad(theta_deg) + roll_rate * t;
      s.rate = roll_rate;
      break;
    case MotionKind::forced_roll: {
      const double A = deg2rad(amplitude_deg), w = frequency;
      s.theta = deg2rad(theta_deg) + A * std::sin(w * t);
      s.rate = A * w * std::cos(w * t);
      a = -A * w * w * std::sin(w * t);
      break;
    }
    case MotionKind::free_roll:  // the dynamics decide; the start is set by the runner
      break;
  }
  if (acc) *acc = a;
  return s;
}

void FlapStudyOptions::validate(double t_end) const {
  if (!enabled) return;
  deformation.validate();
  if (!(std::abs(law.amplitude) <= deg2rad(30.0)))
    throw InputError("flaps.amplitude_deg", "must lie in [-30, 30], got " + std::to_string(rad2deg(law.amplitude)));
  if (!(law.frequency >= 0.0 && law.frequency < 200.0))
    throw InputError("flaps.frequency", "must lie in [0, 200), got " + std::to_string(law.frequency));
  if (!(law.t0 >= 0.0)) throw InputError("flaps.t0", "must be >= 0, got " + std::to_string(law.t0));
  if (trigger_after >= t_end)
    throw InputError("flaps.trigger_after", "lies past time.t_end = " + std::to_string(t_end));
  if (trigger_after < 0.0 && law.t0 >= t_end)
    throw InputError("flaps.t0", "t0 = " + std::to_string(law.t0) + " lies past time.t_end = " + std::to_string(t_end));
  if (law.decay == FlapDecay::exponential && !(law.tau > 0.0))
    throw InputError("flaps.tau", "must be positive for the exponential law");
  if (!(law.rate >= 0.0 && law.rate < 1e3))
    throw InputError("flaps.decay_rate", "must lie in [0, 1000), got " + std::to_string(law.rate));
  if (mass_set) mass.validate();
}

void TimeOptions::validate(bool steady) const {
  if (steady) return;
  if (!(dt > 0.0 && dt < 1.0)) throw InputError("time.dt", "must lie in (0, 1), got " + std::to_string(dt));
  if (!(t_end > 0.0 && t_end < 1e5)) throw InputError("time.t_end", "must lie in (0, 1e5), got " + std::to_string(t_end));
  if (t_end < dt) throw InputError("time.t_end", "is shorter than one step dt");
}

void Study::validate() const {
  if (mode != "conical")
    throw InputError("case.mode", "\"" + mode + "\" is not available; this build solves \"conical\" flows");
  geometry.validate();
  flow.validate();
  grid.validate();
  solver.validate();
  motion.validate();
  if (motion.kind == MotionKind::free_roll) {
    dynamics.validate();
    if (solver.steady) throw InputError("solver.steady", "must be false for motion.kind = \"free-roll\"");
  }
  time.validate(solver.steady);
  if (!(reference.area > 0.0)) throw InputError("reference.area", "must be positive");
  if (!(reference.length > 0.0)) throw InputError("reference.length", "must be positive");
  const double t_end = solver.steady ? 0.0 : time.t_end;
  for (double tc : output.checkpoints)
    if (!(tc > 0.0 && tc <= t_end))
      throw InputError("output.checkpoints", "time " + std::to_string(tc) + " lies outside the run (0, t_end]");
  for (double ts : output.snapshots)
    if (!(ts >= 0.0 && ts <= t_end))
      throw InputError("output.snapshots", "time " + std::to_string(ts) + " lies outside the run [0, t_end]");
  if (disturbance.t >= 0.0) {
    if (motion.kind != MotionKind::free_roll)
      throw InputError("disturbance.t", "a disturbance needs motion.kind = \"free-roll\"");
    if (disturbance.t > t_end) throw InputError("disturbance.t", "lies past time.t_end");
  }
  if (flaps.enabled) {
    if (solver.steady) throw InputError("flaps.enabled", "flaps need a time-accurate study (solver.steady = false)");
    if (motion.kind != MotionKind::free_roll && motion.kind != MotionKind::fixed)
      throw InputError("flaps.enabled", "flaps go with motion.kind = \"free-roll\" or \"fixed\"");
    if (geometry.body != Body::delta) throw InputError("flaps.enabled", "flaps need geometry.body = \"delta\"");
    flaps.validate(time.t_end);
  }
  if (!(std::abs(perturbation) < 0.1))
    throw InputError("solver.perturbation", "must lie in (-0.1, 0.1), got " + std::to_string(perturbation));
}

namespace {

std::string where(const std::string& sec, const std::string& key) { return sec + "." + key; }

struct Reader {
  toml::table& root;
  std::set<std::string> used;

  const toml::node* get(const std::string& sec, const std::string& key) {
    used.insert(where(sec, key));
    const toml::table* t = root[sec].as_table();
    return t ? t->get(key) : nullptr;
  }
  void number(const std::string& sec, const std::string& key, double& out) {
    if (const toml::node* n = get(sec, key)) {
      if (auto v = n->value<double>()) out = *v;
      else throw InputError(where(sec, key), "expected a number");
    }
  }
  void integer(const std::string& sec, const std::string& key, int& out) {
    if (const toml::node* n = get(sec, key)) {
      if (!n->is_integer()) throw InputError(where(sec, key), "expected an integer");
      const int64_t v = *n->value<int64_t>();
      if (v < -1000000 || v > 1000000) throw InputError(where(sec, key), "out of range: " + std::to_string(v));
      out = static_cast<int>(v);
    }
  }
  void boolean(const std::string& sec, const std::string& key, bool& out) {
    if (const toml::node* n = get(sec, key)) {
      if (auto v = n->value<bool>()) out = *v;
      else throw InputError(where(sec, key), "expected true or false");
    }
  }
  bool text(const std::string& sec, const std::string& key, std::string& out) {
    if (const toml::node* n = get(sec, key)) {
      if (auto v = n->value<std::string>()) {
        out = *v;
        return true;
      }
      throw InputError(where(sec, key), "expected a string");
    }
    return false;
  }
  void times(const std::string& sec, const std::string& key, std::vector<double>& out) {
    if (const toml::node* n = get(sec, key)) {
      const toml::array* a = n->as_array();
      if (!a) throw InputError(where(sec, key), "expected a list of times, e.g. [13.02, 23.7]");
      out.clear();
      for (const auto& e : *a) {
        auto v = e.value<double>();
        if (!v) throw InputError(where(sec, key), "expected numbers in the list");
        out.push_back(*v);
      }
    }
  }
  void reject_unknown() {
    for (auto&& [sec, node] : root) {
      const std::string s(sec.str());
      const toml::table* t = node.as_table();
      if (!t) throw InputError(s, "expected a [section]");
      for (auto&& [key, v] : *t) {
        (void)v;
        const std::string k = where(s, std::string(key.str()));
        if (!used.count(k)) throw InputError(k, "unknown key");
      }
    }
  }
};

void apply_override(toml::table& root, const std::string& ov) {
  const auto eq = ov.find('=');
  const auto dot = ov.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw InputError("--set " + ov, "expected section.key=value");
  const std::string sec = ov.substr(0, dot), key = ov.substr(dot + 1, eq - dot - 1), val = ov.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + val);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", val}};  // a bare word is a string
  }
  if (!root.contains(sec)) root.insert(sec, toml::table{});
  toml::table* t = root[sec].as_table();
  if (!t) throw InputError(sec, "is not a section");
  t->insert_or_assign(key, *parsed.get("v"));
}

}  // namespace

Study parse(const std::string& text, const std::string& name, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "line " << e.source().begin.line << ": " << e.description();
    throw InputError(name, os.str());
  }
  for (const auto& ov : overrides) apply_override(root, ov);
  Reader r{root, {}};
  Study s;
  s.name = name;
  r.text("case", "mode", s.mode);
  std::string body = "delta";
  if (r.text("geometry", "body", body)) {
    if (body == "delta") s.geometry.body = Body::delta;
    else if (body == "cone") s.geometry.body = Body::cone;
    else throw InputError("geometry.body", "expected \"delta\" or \"cone\", got \"" + body + "\"");
  }
  r.number("geometry", "sweep_deg", s.geometry.sweep_deg);
  r.number("geometry", "thickness_ratio", s.geometry.thickness_ratio);
  r.number("geometry", "cone_half_angle_deg", s.geometry.cone_half_angle_deg);
  r.number("flow", "mach", s.flow.mach);
  r.number("flow", "alpha_deg", s.flow.alpha_deg);
  r.number("flow", "gamma", s.flow.gamma);
  r.integer("grid", "ni", s.grid.ni);
  r.integer("grid", "nj", s.grid.nj);
  r.integer("grid", "nk", s.grid.nk);
  r.number("grid", "outer_radius", s.grid.outer_radius);
  r.number("grid", "stretching", s.grid.stretching);
  r.number("grid", "axial_step", s.grid.axial_step);
  r.boolean("solver", "steady", s.solver.steady);
  r.integer("solver", "max_iters", s.solver.max_iters);
  r.number("solver", "cfl", s.solver.cfl);
  r.number("solver", "k2", s.solver.k2);
  r.number("solver", "k4", s.solver.k4);
  r.integer("solver", "subiterations", s.solver.subiterations);
  r.integer("solver", "cfl_ramp", s.solver.cfl_ramp);
  r.number("solver", "residual_drop", s.solver.residual_drop);
  r.number("solver", "implicit_dissipation", s.solver.implicit_dissipation);
  r.number("solver", "martinelli_exponent", s.solver.martinelli_exponent);
  r.number("solver", "perturbation", s.perturbation);
  std::string kind = "fixed";
  if (r.text("motion", "kind", kind)) {
    static const std::map<std::string, MotionKind> kinds = {{"fixed", MotionKind::fixed},
                                                            {"roll-rate", MotionKind::roll_rate},
                                                            {"forced-roll", MotionKind::forced_roll},
                                                            {"free-roll", MotionKind::free_roll}};
    auto it = kinds.find(kind);
    if (it == kinds.end())
      throw InputError("motion.kind", "expected fixed, roll-rate, forced-roll or free-roll, got \"" + kind + "\"");
    s.motion.kind = it->second;
  }
  r.number("motion", "theta_deg", s.motion.theta_deg);
  r.number("motion", "roll_rate", s.motion.roll_rate);
  r.number("motion", "amplitude_deg", s.motion.amplitude_deg);
  r.number("motion", "frequency", s.motion.frequency);
  r.number("dynamics", "inertia", s.dynamics.roll.inertia);
  r.number("dynamics", "damping", s.dynamics.roll.damping);
  r.number("dynamics", "stiffness", s.dynamics.roll.stiffness);
  r.number("dynamics", "theta0_deg", s.dynamics.theta0_deg);
  r.number("dynamics", "theta_dot0_deg", s.dynamics.theta_dot0_deg);
  r.text("dynamics", "coupling", s.dynamics.coupling);
  r.number("time", "dt", s.time.dt);
  r.number("time", "t_end", s.time.t_end);
  s.reference.area = s.geometry.planform_area();
  if (r.get("reference", "area")) {
    r.number("reference", "area", s.reference.area);
    s.reference_area_set = true;
  }
  r.number("reference", "length", s.reference.length);
  r.boolean("flaps", "enabled", s.flaps.enabled);
  r.number("flaps", "hinge_fraction", s.flaps.deformation.hinge_fraction);
  r.number("flaps", "mesh_reynolds", s.flaps.deformation.mesh_reynolds);
  r.number("flaps", "nd_tolerance", s.flaps.deformation.tolerance);
  r.integer("flaps", "nd_iterations", s.flaps.deformation.max_iterations);
  r.number("flaps", "nd_pressure", s.flaps.deformation.pressure_coefficient);
  std::string law = "sine";
  if (r.text("flaps", "law", law)) {
    if (law == "sine") s.flaps.law.decay = FlapDecay::none;
    else if (law == "decaying") s.flaps.law.decay = FlapDecay::decaying;
    else if (law == "exponential") s.flaps.law.decay = FlapDecay::exponential;
    else throw InputError("flaps.law", "expected sine, decaying or exponential, got \"" + law + "\"");
  }
  double amp_deg = 0.0;
  r.number("flaps", "amplitude_deg", amp_deg);
  s.flaps.law.amplitude = deg2rad(amp_deg);
  r.number("flaps", "frequency", s.flaps.law.frequency);
  r.number("flaps", "t0", s.flaps.law.t0);
  r.number("flaps", "tau", s.flaps.law.tau);
  r.number("flaps", "decay_rate", s.flaps.law.rate);
  r.number("flaps", "trigger_after", s.flaps.trigger_after);
  std::string model = "linear";
  if (r.text("flaps", "model", model)) {
    if (model == "linear") s.flaps.model = FlapModel::linear;
    else if (model == "nonlinear") s.flaps.model = FlapModel::nonlinear;
    else throw InputError("flaps.model", "expected linear or nonlinear, got \"" + model + "\"");
  }
  for (const char* k : {"ixx1", "ixx2", "m2", "l1", "l2"})
    if (r.get("flaps", k)) s.flaps.mass_set = true;
  r.number("flaps", "ixx1", s.flaps.mass.ixx1);
  r.number("flaps", "ixx2", s.flaps.mass.ixx2);
  r.number("flaps", "m2", s.flaps.mass.m2);
  r.number("flaps", "l1", s.flaps.mass.l1);
  r.number("flaps", "l2", s.flaps.mass.l2);
  r.number("disturbance", "t", s.disturbance.t);
  r.number("disturbance", "theta_deg", s.disturbance.theta_deg);
  r.number("disturbance", "theta_dot_deg", s.disturbance.theta_dot_deg);
  r.times("output", "checkpoints", s.output.checkpoints);
  r.times("output", "snapshots", s.output.snapshots);
  r.boolean("output", "plots", s.output.plots);
  r.boolean("output", "vtk", s.output.vtk);
  r.reject_unknown();
  if (!s.reference_area_set) s.reference.area = s.geometry.planform_area();
  s.validate();
  return s;
}

Study load(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot open the study file");
  std::stringstream ss;
  ss << in.rdbuf();
  Study s = parse(ss.str(), file.stem().string(), overrides);
  return s;
}

}  // namespace wr::study
