#include "core/io/history.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/types.hpp"

namespace wr {

void RollHistory::enable_flaps() {
  if (has_flaps()) {
    with_flaps_ = true;
    return;
  }
  with_flaps_ = true;
  flap.assign(t.size(), 0.0);
  flap_rate.assign(t.size(), 0.0);
  flap_acc.assign(t.size(), 0.0);
}

void RollHistory::append(const Row& r) {
  t.push_back(r.t);
  theta.push_back(r.theta);
  rate.push_back(r.rate);
  acceleration.push_back(r.acceleration);
  cr.push_back(r.cr);
  cn.push_back(r.cn);
  subiteration_drop.push_back(r.subiteration_drop);
  if (has_flaps()) {
    flap.push_back(r.flap);
    flap_rate.push_back(r.flap_rate);
    flap_acc.push_back(r.flap_acc);
  }
}

void RollHistory::truncate(size_t n) {
  for (auto* c : {&t, &theta, &rate, &acceleration, &cr, &cn, &subiteration_drop, &flap, &flap_rate, &flap_acc})
    if (c->size() > n) c->resize(n);
}

RollHistory RollHistory::window(double t0, double t1) const {
  if (t.empty()) throw InputError("--from/--to", "the history is empty");
  if (t0 > t1) throw InputError("--from/--to", "the window starts after it ends");
  if (t0 > t.back() || t1 < t.front())
    throw InputError("--from/--to", "window [" + std::to_string(t0) + ", " + std::to_string(t1) +
                                        "] lies outside the data [" + std::to_string(t.front()) +
                                        ", " + std::to_string(t.back()) + "]");
  RollHistory w;
  if (has_flaps()) w.enable_flaps();
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t0 && t[i] <= t1) w.append(row(i));
  return w;
}

RollHistory::Row RollHistory::row(size_t i) const {
  // Histories assembled by hand may fill only some columns: the others read as 0.
  auto at = [i](const std::vector<double>& c) { return i < c.size() ? c[i] : 0.0; };
  Row r{at(t), at(theta), at(rate), at(acceleration), at(cr), at(cn), at(subiteration_drop)};
  r.flap = at(flap);
  r.flap_rate = at(flap_rate);
  r.flap_acc = at(flap_acc);
  return r;
}

RollHistory RollHistory::repeated(double t_end) const {
  if (t.size() < 2 || !(t.back() > t.front()))
    throw std::invalid_argument("RollHistory::repeated: not one period");
  const double T = t.back() - t.front();
  RollHistory r;
  if (has_flaps()) r.enable_flaps();
  // Each period's rows but its last (the next period's first), until a row reaches t_end.
  for (long p = 0;; ++p)
    for (size_t i = 0; i + 1 < t.size(); ++i) {
      Row one = row(i);
      one.t += static_cast<double>(p) * T;
      r.append(one);
      if (one.t >= t_end) return r;
    }
}

std::vector<double> RollHistory::theta_deg() const {
  std::vector<double> d(theta.size());
  std::transform(theta.begin(), theta.end(), d.begin(), rad2deg);
  return d;
}

std::string history_csv(const RollHistory& h) {
  std::ostringstream os;
  os.precision(12);
  const bool flaps = h.has_flaps();
  os << "t,theta_deg,theta_dot_deg,theta_ddot_deg,Cr,Cn,subiteration_drop";
  if (flaps) os << ",theta21_deg,theta21_dot_deg,theta21_ddot_deg";
  os << '\n';
  for (size_t i = 0; i < h.size(); ++i) {
    os << h.t[i] << ',' << rad2deg(h.theta[i]) << ',' << rad2deg(h.rate[i]) << ',' << rad2deg(h.acceleration[i])
       << ',' << h.cr[i] << ',' << h.cn[i] << ',' << h.subiteration_drop[i];
    if (flaps) os << ',' << rad2deg(h.flap[i]) << ',' << rad2deg(h.flap_rate[i]) << ',' << rad2deg(h.flap_acc[i]);
    os << '\n';
  }
  return os.str();
}

RollHistory parse_history_csv(const std::string& text, const std::string& name, size_t min_rows) {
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
    if (!col.count(need)) throw InputError(name, std::string("missing column \"") + need + "\" (not a time-accurate history?)");
  auto index = [&](const char* c) { return col.count(c) ? col[c] : -1; };
  const int it = index("t"), ith = index("theta_deg"), ird = index("theta_dot_deg"), iac = index("theta_ddot_deg"),
            icr = index("Cr"), icn = index("Cn"), idr = index("subiteration_drop");
  const bool flaps = col.count("theta21_deg") && col.count("theta21_dot_deg") && col.count("theta21_ddot_deg");
  const int if0 = index("theta21_deg"), if1 = index("theta21_dot_deg"), if2 = index("theta21_ddot_deg");
  const int need = flaps ? std::max({it, ith, ird, iac, icr, icn, idr, if0, if1, if2})
                         : std::max({it, ith, ird, iac, icr, icn, idr});
  RollHistory h;
  if (flaps) h.enable_flaps();
  std::string line;
  int lineno = 1;
  std::vector<double> v;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    v.clear();
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) {
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || !std::isfinite(x))
        throw InputError(name, "line " + std::to_string(lineno) + ": \"" + cell + "\" is not a finite number");
      v.push_back(x);
    }
    if (static_cast<int>(v.size()) <= need)
      throw InputError(name, "line " + std::to_string(lineno) + ": too few columns");
    auto at = [&](int c) { return c >= 0 ? v[static_cast<size_t>(c)] : 0.0; };
    RollHistory::Row r{at(it), deg2rad(at(ith)), deg2rad(at(ird)), deg2rad(at(iac)), at(icr), at(icn), at(idr)};
    if (flaps) {
      r.flap = deg2rad(at(if0));
      r.flap_rate = deg2rad(at(if1));
      r.flap_acc = deg2rad(at(if2));
    }
    h.append(r);
  }
  if (h.size() < min_rows)
    throw InputError(name, "too few rows (" + std::to_string(h.size()) + "; at least " + std::to_string(min_rows) + ")");
  return h;
}

RollHistory read_history_csv(const std::filesystem::path& file, size_t min_rows) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), "cannot open the history");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_history_csv(ss.str(), file.string(), min_rows);
}

std::string convergence_csv(const std::vector<double>& residuals, const std::vector<double>& cn,
                            const std::vector<double>& cr) {
  std::ostringstream os;
  os.precision(12);
  os << "iteration,residual,Cn,Cr\n";
  for (size_t n = 0; n < residuals.size() && n < cn.size() && n < cr.size(); ++n)
    os << n + 1 << ',' << residuals[n] << ',' << cn[n] << ',' << cr[n] << '\n';
  return os.str();
}

}  // namespace wr
