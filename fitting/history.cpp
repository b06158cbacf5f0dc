#include "fitting/history.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/types.hpp"

namespace wr::fitting {

RollHistory RollHistory::window(double t0, double t1) const {
  if (t.empty()) throw InputError("--from/--to", "the history is empty");
  if (t0 > t1) throw InputError("--from/--to", "the window starts after it ends");
  if (t0 > t.back() || t1 < t.front())
    throw InputError("--from/--to", "window [" + std::to_string(t0) + ", " + std::to_string(t1) +
                                        "] lies outside the data [" + std::to_string(t.front()) + ", " +
                                        std::to_string(t.back()) + "]");
  RollHistory w;
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t0 && t[i] <= t1) {
      w.t.push_back(t[i]);
      w.theta.push_back(theta[i]);
      w.rate.push_back(rate[i]);
      w.cr.push_back(cr[i]);
      if (has_flaps()) {
        w.flap.push_back(flap[i]);
        w.flap_rate.push_back(flap_rate[i]);
        w.flap_acc.push_back(flap_acc[i]);
      }
    }
  return w;
}

RollHistory parse_history(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string header;
  if (!std::getline(in, header)) throw InputError(name, "empty file");
  std::map<std::string, int> col;
  {
    std::istringstream hs(header);
    std::string c;
    int n = 0;
    while (std::getline(hs, c, ',')) {
      while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
      col[c] = n++;
    }
  }
  for (const char* need : {"t", "theta_deg", "theta_dot_deg", "Cr"})
    if (!col.count(need)) throw InputError(name, std::string("missing column \"") + need + "\"");
  const int it = col["t"], ith = col["theta_deg"], ird = col["theta_dot_deg"], icr = col["Cr"];
  const bool flaps = col.count("theta21_deg") && col.count("theta21_dot_deg") && col.count("theta21_ddot_deg");
  const int if0 = flaps ? col["theta21_deg"] : 0, if1 = flaps ? col["theta21_dot_deg"] : 0,
            if2 = flaps ? col["theta21_ddot_deg"] : 0;
  RollHistory h;
  std::string line;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::vector<double> v;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) {
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || !std::isfinite(x))
        throw InputError(name, "line " + std::to_string(lineno) + ": \"" + cell + "\" is not a finite number");
      v.push_back(x);
    }
    const int need = std::max({it, ith, ird, icr, if0, if1, if2});
    if (static_cast<int>(v.size()) <= need)
      throw InputError(name, "line " + std::to_string(lineno) + ": too few columns");
    h.t.push_back(v[it]);
    h.theta.push_back(deg2rad(v[ith]));
    h.rate.push_back(deg2rad(v[ird]));
    h.cr.push_back(v[icr]);
    if (flaps) {
      h.flap.push_back(deg2rad(v[if0]));
      h.flap_rate.push_back(deg2rad(v[if1]));
      h.flap_acc.push_back(deg2rad(v[if2]));
    }
  }
  if (h.size() < 20) throw InputError(name, "too few rows (" + std::to_string(h.size()) + "; at least 20)");
  return h;
}

RollHistory read_history(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot open the history");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_history(ss.str(), file.string());
}

}  // namespace wr::fitting
