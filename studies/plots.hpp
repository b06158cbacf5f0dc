// PNG plots through gnuplot (Debian's gnuplot-nox).  Plotting is a convenience:
// when gnuplot is missing the run still succeeds and says so.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace wr::study {

/// Runs a gnuplot script with `dir` as the working folder.  Returns false
/// (and prints one warning line) when gnuplot is missing or fails.
bool gnuplot(const std::filesystem::path& dir, const std::string& script);
/// The same, gnuplot's messages kept in `log` there until it succeeds.
bool gnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& log);

/// Plots of one folder gathered while a run writes its outputs and drawn together at
/// the end, shared among several gnuplots running at once (one a core): a periodic
/// flow's instances have a dozen plots, and their rendering, not the flow, is most of a
/// short harmonic-balance run.  `draw` returns false if any gnuplot failed (each warned).
class PlotBatch {
 public:
  explicit PlotBatch(std::filesystem::path dir) : dir_(std::move(dir)) {}
  /// One script (several plots in it are drawn by the same gnuplot, in order).
  void add(std::string script);
  /// Draws what was added with up to `processes` gnuplots at once, and forgets it.
  bool draw(int processes = PlotBatch::processes());
  /// The machine's cores.
  static int processes();

 private:
  std::filesystem::path dir_;
  std::vector<std::string> scripts_;
};

/// `prefix` names the input files and the PNG (snapshots: "snapshot_t13.0200_").
/// Fig. 11: theta, C_r and C_n over one cycle [t0, t1] of a limit cycle, its quarters marked.
std::string cycle_script(const std::string& title, double t0, double t1);
/// Fig. 14: the primary vortices' least Cp against the roll angle at each station
/// (tags "x0.54_" ...), rows of vortex.csv from t_from on.
std::string vortex_script(const std::string& title, const std::vector<std::string>& tags, double t_from);
std::string surface_cp_script(const std::string& title, const std::string& prefix = "",
                              const std::string& station = "x = 1");
std::string crossflow_script(const std::string& title, double half_width, double vector_scale,
                             const std::string& prefix = "", const std::string& station = "x = 1");
/// Fig. 15-style: C_r and its fit; M_r with theta; M_d with theta' (from fit.csv).
std::string fit_script(const std::string& title);
/// Fig. 2-style phase planes: theta' vs theta, C_r vs theta, C_n vs theta.
std::string phase_plane_script(const std::string& title);
/// A flow mode's crossflow plane (FILE.dat of io::mode_crossflow_table): the pressure
/// perturbation in colour (symmetric range) and the velocity perturbation as vectors.
std::string mode_script(const std::string& title, double half_width, const std::string& file, const std::string& what);
std::string residual_script(const std::string& title);
/// Forced roll: C_r against theta (loop.png), the analysed cycles [t0, t1] drawn
/// over the whole run, with the fitted linear loop C_r = mean + Cr_theta (theta -
/// theta0) + Cr_thetadot theta'.
std::string cr_loop_script(const std::string& title, double t0, double t1, double cr_theta, double cr_thetadot,
                           double cr_mean, double theta0_deg);
/// `flaps`: the history has the flap columns, and theta21 is drawn beside theta.
std::string time_history_script(const std::string& title, bool flaps = false);

}  // namespace wr::study
