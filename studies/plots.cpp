#include "studies/plots.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <thread>

namespace wr::study {

bool gnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& log) {
  const std::string cmd = "cd '" + dir.string() + "' && gnuplot 2>" + log;
  FILE* p = ::popen(cmd.c_str(), "w");
  if (!p) {
    std::fprintf(stderr, "wingrock: warning: cannot start gnuplot; no PNG plots\n");
    return false;
  }
  std::fwrite(script.data(), 1, script.size(), p);
  const int rc = ::pclose(p);
  std::error_code ec;
  if (rc != 0) {
    // Kept apart: the next plot's log would replace it.
    std::filesystem::rename(dir / log, dir / "gnuplot_error.log", ec);
    std::fprintf(stderr, "wingrock: warning: gnuplot failed in %s (see gnuplot_error.log there); PNG plots may be missing\n",
                 dir.string().c_str());
    return false;
  }
  std::filesystem::remove(dir / log, ec);
  return true;
}

bool gnuplot(const std::filesystem::path& dir, const std::string& script) {
  return gnuplot(dir, script, "gnuplot.log");
}

void PlotBatch::add(std::string script) {
  if (!script.empty()) scripts_.push_back(std::move(script));
}

bool PlotBatch::draw(int processes) {
  const int n = static_cast<int>(scripts_.size());
  const int p = std::clamp(processes, 1, std::max(n, 1));
  // Gnuplot w draws scripts w, w + p, ...: a periodic flow's instances (one script each)
  // are dealt out evenly.
  std::vector<std::string> shares(static_cast<size_t>(p));
  for (int s = 0; s < n; ++s)
    shares[static_cast<size_t>(s % p)].append("reset\n").append(scripts_[static_cast<size_t>(s)]);
  scripts_.clear();
  std::vector<char> ok(static_cast<size_t>(p), 1);
  std::vector<std::thread> team;
  for (int w = 1; w < p; ++w)
    team.emplace_back([&, w] {
      ok[static_cast<size_t>(w)] =
          gnuplot(dir_, shares[static_cast<size_t>(w)], "gnuplot" + std::to_string(w) + ".log");
    });
  if (n > 0) ok[0] = gnuplot(dir_, shares[0], "gnuplot.log");
  for (auto& t : team) t.join();
  return std::all_of(ok.begin(), ok.end(), [](char c) { return c != 0; });
}

int PlotBatch::processes() {
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

namespace {
const char* kHead = "set terminal pngcairo size 900,650 enhanced font 'Sans,11'\nset grid\nset termoption noenhanced\n";
}

std::string surface_cp_script(const std::string& title, const std::string& prefix, const std::string& station) {
  std::ostringstream os;
  os << kHead << "set datafile separator ','\nset output '" << prefix << "surface_cp.png'\n"
     << "set title '" << title << ": surface pressure at " << station << "'\n"
     << "set xlabel 'y / x'\nset ylabel '-C_p'\n"
     << "plot '" << prefix << "surface_cp.csv' skip 1 using 2:($3>=0?-$4:1/0) with linespoints pt 7 ps 0.6 title 'upper (leeward)', \\\n"
     << "     '' skip 1 using 2:($3<0?-$4:1/0) with linespoints pt 7 ps 0.6 title 'lower (windward)'\n";
  return os.str();
}

std::string crossflow_script(const std::string& title, double w, double vs, const std::string& prefix,
                             const std::string& station) {
  std::ostringstream os;
  os << kHead << "set output '" << prefix << "crossflow.png'\nset title '" << title
     << ": C_p contours and crossflow velocity at " << station << "'\n"
     << "set xlabel 'y / x'\nset ylabel 'z / x'\nset size ratio -1\n"
     << "set xrange [" << -w << ":" << w << "]\nset yrange [" << -0.6 * w << ":" << w << "]\n"
     << "set view map\nset pm3d map corners2color c1\nset palette rgb 33,13,10\nset cblabel 'C_p'\n"
     << "splot '" << prefix << "crossflow.dat' using 1:2:3 with pm3d notitle, \\\n"
     << "      '' every 1:2 using 1:2:(0):($4*" << vs << "):($5*" << vs
     << "):(0) with vectors head size 0.003,20 lc rgb 'black' notitle\n";
  return os.str();
}

std::string mode_script(const std::string& title, double w, const std::string& file, const std::string& what) {
  std::ostringstream os;
  // The mode's own scale: the vectors drawn to a fixed fraction of the plot.
  // (stats before the ranges: a one-column stats is filtered by the x range.)  The
  // scales over the plotted window only: cells near the far field do not set them.
  os << kHead << "stats '" << file << ".dat' using ((abs($1) < " << w << " && $2 > " << -0.6 * w << " && $2 < " << w
     << ") ? sqrt($4**2 + $5**2) : 0) nooutput\nvmax = STATS_max\n"
     << "stats '" << file << ".dat' using ((abs($1) < " << w << " && $2 > " << -0.6 * w << " && $2 < " << w
     << ") ? abs($3) : 0) nooutput\ncmax = STATS_max\n"
     << "set output '" << file << ".png'\nset title '" << title << ": " << what << "'\n"
     << "set xlabel 'y / x'\nset ylabel 'z / x'\nset size ratio -1\n"
     << "set xrange [" << -w << ":" << w << "]\nset yrange [" << -0.6 * w << ":" << w << "]\n"
     << "set cbrange [-cmax:cmax]\nset view map\nset pm3d map corners2color c1\n"
     << "set palette defined (-1 'blue', 0 'white', 1 'red')\nset cblabel 'pressure perturbation (C_p)'\n"
     << "splot '" << file << ".dat' using 1:2:3 with pm3d notitle, \\\n"
     << "      '' every 1:2 using 1:2:(0):($4*" << 0.06 * w << "/vmax):($5*" << 0.06 * w
     << "/vmax):(0) with vectors head size 0.003,20 lc rgb 'black' notitle\n";
  return os.str();
}

std::string residual_script(const std::string& title) {
  std::ostringstream os;
  os << kHead << "set datafile separator ','\nset output 'residual.png'\nset title '" << title
     << ": convergence'\nset xlabel 'iteration'\nset ylabel 'RMS density residual'\nset logscale y\n"
     << "plot 'history.csv' skip 1 using 1:2 with lines lw 2 title 'residual'\n";
  return os.str();
}

std::string time_history_script(const std::string& title, bool flaps) {
  std::ostringstream os;
  os << kHead << "set datafile separator ','\nset output 'history.png'\nset multiplot layout 3,1 title '" << title
     << "'\nset xlabel 't'\n";
  if (flaps)  // the flap angle theta21 beside the roll (column 8)
    os << "set ylabel 'angle (deg)'\nset key top right\nplot 'history.csv' skip 1 using 1:2 with lines lw 2 title "
          "'theta', '' skip 1 using 1:8 with lines lw 2 title 'theta21 (flap)'\nunset key\n";
  else
    os << "set ylabel 'theta (deg)'\nplot 'history.csv' skip 1 using 1:2 with lines lw 2 notitle\n";
  os << "set ylabel 'C_r'\nplot 'history.csv' skip 1 using 1:5 with lines lw 2 notitle\n"
     << "set ylabel 'C_n'\nplot 'history.csv' skip 1 using 1:6 with lines lw 2 notitle\nunset multiplot\n";
  return os.str();
}

std::string cycle_script(const std::string& title, double t0, double t1) {
  std::ostringstream os;
  os << kHead << "set datafile separator ','\nset output 'cycle.png'\nset multiplot layout 3,1 title '" << title
     << ": one cycle of the limit cycle, t = " << t0 << " to " << t1 << " (quarters marked 1-5)'\n"
     << "set xlabel 't'\nset xrange [" << t0 << ":" << t1 << "]\n";
  for (int q = 0; q <= 4; ++q) {
    const double tq = t0 + 0.25 * q * (t1 - t0);
    os << "set arrow " << q + 1 << " from first " << tq << ", graph 0 to first " << tq << ", graph 1 nohead dt 3 lc rgb 'gray'\n"
       << "set label " << q + 1 << " '" << q + 1 << "' at first " << tq << ", graph 1.06 center\n";
  }
  os << "set ylabel 'theta (deg)'\nplot 'history.csv' skip 1 using 1:2 with lines lw 2 notitle\n"
     << "set ylabel 'C_r'\nplot 'history.csv' skip 1 using 1:5 with lines lw 2 notitle\n"
     << "set ylabel 'C_n'\nplot 'history.csv' skip 1 using 1:6 with lines lw 2 notitle\nunset multiplot\n";
  return os.str();
}

std::string vortex_script(const std::string& title, const std::vector<std::string>& tags, double t_from) {
  std::ostringstream os;
  os << kHead << "set datafile separator ','\nset output 'vortex.png'\nset multiplot layout " << tags.size()
     << ",1 title '" << title << ": primary vortex cores, t >= " << t_from << "'\n"
     << "set xlabel 'theta (deg)'\nset ylabel 'C_p min'\n";
  for (size_t s = 0; s < tags.size(); ++s) {
    const int col = 3 + 6 * static_cast<int>(s);  // left cp_min; right cp_min at col + 3
    std::string station = tags[s].substr(1, tags[s].size() - 2);
    os << "set title 'x = " << station << "'\n"
       << "plot 'vortex.csv' skip 1 using ($1>=" << t_from << "?$2:1/0):" << col
       << " with lines lw 2 title 'left (y < 0)', '' skip 1 using ($1>=" << t_from << "?$2:1/0):" << col + 3
       << " with lines lw 2 title 'right (y > 0)'\n";
  }
  os << "unset multiplot\n";
  return os.str();
}

std::string fit_script(const std::string& title) {
  std::ostringstream os;
  os << "set terminal pngcairo size 900,900 font 'Sans,11'\nset grid\nset termoption noenhanced\n"
     << "set datafile separator ','\nset output 'fit.png'\nset multiplot layout 3,1 title '" << title
     << "'\nset xlabel 't'\n"
     << "set ylabel 'C_r'\nplot 'fit.csv' skip 1 using 1:4 with lines lw 2 title 'simulation', '' skip 1 using 1:5 "
        "with lines dt 2 lw 2 title 'fitted'\n"
     << "set ylabel 'M_r'\nset y2label 'theta (deg)'\nset y2tics\nplot 'fit.csv' skip 1 using 1:6 with lines lw 2 "
        "title 'M_r', '' skip 1 using 1:2 axes x1y2 with lines dt 2 title 'theta'\n"
     << "set ylabel 'M_d'\nset y2label 'dtheta/dt (deg)'\nplot 'fit.csv' skip 1 using 1:7 with lines lw 2 title "
        "'M_d', '' skip 1 using 1:3 axes x1y2 with lines dt 2 title 'dtheta/dt'\nunset multiplot\n";
  return os.str();
}

std::string phase_plane_script(const std::string& title) {
  std::ostringstream os;
  os << "set terminal pngcairo size 1400,450 enhanced font 'Sans,11'\nset grid\nset termoption noenhanced\n"
     << "set datafile separator ','\nset output 'phase.png'\nset multiplot layout 1,3 title '" << title
     << ": phase planes'\nset xlabel 'theta (deg)'\n"
     << "set ylabel 'dtheta/dt (deg)'\nplot 'history.csv' skip 1 using 2:3 with lines notitle\n"
     << "set ylabel 'C_r'\nplot 'history.csv' skip 1 using 2:5 with lines notitle\n"
     << "set ylabel 'C_n'\nplot 'history.csv' skip 1 using 2:6 with lines notitle\nunset multiplot\n";
  return os.str();
}

std::string cr_loop_script(const std::string& title, double t0, double t1, double cr_theta, double cr_thetadot,
                           double cr_mean, double theta0_deg) {
  std::ostringstream os;
  os.precision(10);
  // theta and theta' in degrees in history.csv: the derivatives are per rad.
  os << "set terminal pngcairo size 900,650 font 'Sans,11'\nset grid\nset termoption noenhanced\n"
     << "set datafile separator ','\nset output 'loop.png'\nset title '" << title
     << ": C_r against theta (forced roll)'\nset xlabel 'theta (deg)'\nset ylabel 'C_r'\nset key bottom right\n"
     << "d2r = pi / 180\n"
     << "plot 'history.csv' skip 1 using 2:($1 < " << t0 << " ? $5 : 1/0) with lines lc rgb '#bbbbbb' title 'transient', "
     << "'' skip 1 using 2:($1 >= " << t0 << " && $1 <= " << t1 << " ? $5 : 1/0) with lines lw 2 lc 1 title "
     << "'cycles analysed', '' skip 1 using 2:($1 >= " << t0 << " && $1 <= " << t1 << " ? " << cr_mean << " + "
     << cr_theta << " * ($2 - " << theta0_deg << ") * d2r + " << cr_thetadot
     << " * $3 * d2r : 1/0) with lines dt 2 lw 2 lc 3 title sprintf('harmonic fit: Cr_theta %.4f, Cr_thetadot %.4f', "
     << cr_theta << ", " << cr_thetadot << ")\n";
  return os.str();
}

}  // namespace wr::study
