// `wingrock fit` and `wingrock phase`: the fitting/ folder's command-line front ends.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace wr::study {

struct FitCommand {
  std::filesystem::path history;  // the first input (a history.csv, or a run folder's)
  std::vector<std::filesystem::path> inputs;  // all of them: run folders or history.csv files
  std::string model = "12-term";  // or "lag": the model with the flow's state (several inputs)
  std::string lag_terms = "1";    // phi_k of the lag's input: 1, 3, 5, 6
  bool added_inertia = false;     // the lag model's theta'' term
  std::string flap_terms;         // lag model: the flap's quasi-steady terms, of f1, f2, f3
  bool flap_lag = false;          // lag model: the flap's own state
  bool second_lag = false;        // lag model: a second, linear lag of the roll
  bool equal_weights = false;     // lag model: each run's misfit scaled by its C_r's RMS
  std::vector<double> cycle_damping;  // lag model: the free wing's limit cycle at these dampings
  std::optional<double> from, to;
  std::string terms;  // "a1,a2,..." or empty for all twelve
  std::string loss = "squared";
  double loss_scale = 0.0;
  std::filesystem::path out;
  std::optional<double> inertia, damping, stiffness;
  bool output_error = false;  // also fit by output error (needs inertia, damping, stiffness)
};

/// Writes model.json, fit.csv, summary.json and fit.png into `out`; returns summary text.
std::string run_fit(const FitCommand& c);

/// `fit --model lag`, into the work folder `c.out` (studies/lag_fit_verb.cpp).
std::string run_fit_lag(const FitCommand& c);

}  // namespace wr::study

namespace wr::study {

struct PhaseCommand {
  std::filesystem::path model;
  std::optional<double> inertia, damping, stiffness;
  std::filesystem::path out;
  double range_deg = 60.0;  // initial states and searches over |theta| <= range
  double t_end = 60.0;
  std::filesystem::path history;  // the simulation's trajectory to overlay (default: the model's)
  std::string hopf;               // "damping", "stiffness" or "a1".."a12": the Hopf point in it
  std::vector<double> hopf_range; // [lo, hi] of that parameter
  int bifurcation = 0;             // > 0: the limit cycles at so many values of the --hopf parameter
  std::filesystem::path cfd;       // CSV of CFD cycles (parameter, amplitude_deg) for the bifurcation diagram
  std::vector<std::string> marks;  // "label=value": vertical lines on the diagram (other onset estimates)
};

/// "t,theta_deg,theta_dot_deg" rows of a trajectory (rad in, degrees out): the
/// simulation and model tracks of the phase plots.
std::string trajectory_csv(const std::vector<double>& t, const std::vector<double>& theta,
                           const std::vector<double>& rate, double t_offset = 0.0);

/// One limit cycle of a bifurcation diagram (amplitude in degrees).
struct BifurcationCycle {
  double amplitude_deg = 0.0, period = 0.0;
  bool stable = true;
  double multiplier = 0.0;  // the Floquet (Poincare) multiplier, 0 where not computed
};

/// Writes bifurcation.csv, bifurcation_equilibrium.csv, bifurcation.png (and the CFD
/// cycles of c.cfd, the marks of c.marks) over c.hopf_range at c.bifurcation values:
/// the cycles and the equilibrium's growth rate at each value, the Hopf point.
void write_bifurcation_diagram(const PhaseCommand& c,
                               const std::function<std::vector<BifurcationCycle>(double)>& cycles_at,
                               const std::function<double(double)>& growth_at, std::optional<double> hopf);

/// `phase` of a lag model (studies/lag_fit_verb.cpp): trajectories of its three states
/// projected on theta-theta', its equilibrium's eigenvalues, its limit cycle, and the
/// CFD history it was fitted to (or --history) with the model's run from its start.
std::string run_phase_lag(const PhaseCommand& c, const std::filesystem::path& model);

/// Writes portrait.csv, phase_portrait.png and summary.json (lc_amplitude_deg,
/// lc_period, limit_cycles, equilibria) into `out`; returns the summary text.
std::string run_phase(const PhaseCommand& c);

}  // namespace wr::study
