#include "studies/fit_verb.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/output.hpp"
#include "core/types.hpp"
#include "fitting/equation_error.hpp"
#include "studies/plots.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace wr::study {

namespace {

std::vector<int> parse_terms(const std::string& s) {
  std::vector<int> out;
  if (s.empty()) {
    for (int k = 1; k <= 12; ++k) out.push_back(k);
    return out;
  }
  std::istringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.size() < 2 || (item[0] != 'a' && item[0] != 'A'))
      throw InputError("--terms", "expected a list like a1,a2,a5; got \"" + item + "\"");
    try {
      out.push_back(std::stoi(item.substr(1)));
    } catch (const std::exception&) {
      throw InputError("--terms", "expected a list like a1,a2,a5; got \"" + item + "\"");
    }
  }
  return out;
}

// Inertia, damping and stiffness of the run that wrote the history, when its
// summary.json (written beside history.csv) records them.
void known_dynamics(const fs::path& history, json& model) {
  const fs::path summary = history.parent_path() / "summary.json";
  std::ifstream in(summary);
  if (!in) return;
  try {
    const json s = json::parse(in);
    if (s.contains("dynamics")) model["dynamics"] = s["dynamics"];
  } catch (const std::exception&) {
  }
}

}  // namespace

std::string run_fit(const FitCommand& c) {
  fitting::FitOptions opt;
  opt.terms = parse_terms(c.terms);
  if (c.loss == "huber") opt.loss = fitting::Loss::huber;
  else if (c.loss == "cauchy") opt.loss = fitting::Loss::cauchy;
  else if (c.loss != "squared") throw InputError("--loss", "expected huber, cauchy or squared, got \"" + c.loss + "\"");
  opt.loss_scale = c.loss_scale;
  opt.validate();
  const fitting::RollHistory all = fitting::read_history(c.history);
  const fitting::RollHistory h = all.window(c.from.value_or(all.t.front()), c.to.value_or(all.t.back()));
  const fitting::FitResult r = fitting::fit_equation_error(h, opt);

  json model;
  model["units"] = "rad";
  model["method"] = "equation-error";
  model["history"] = fs::absolute(c.history).string();
  model["window"] = {h.t.front(), h.t.back()};
  model["samples"] = r.samples;
  for (int k : r.terms) {
    model["coefficients"]["a" + std::to_string(k)] = r.a[k - 1];
    model["std_errors"]["a" + std::to_string(k)] = r.std_error[k - 1];
  }
  model["r2"] = r.r2;
  model["rms"] = r.rms;
  model["condition"] = r.condition;
  known_dynamics(c.history, model);
  if (c.inertia) model["dynamics"]["inertia"] = *c.inertia;
  if (c.damping) model["dynamics"]["damping"] = *c.damping;
  if (c.stiffness) model["dynamics"]["stiffness"] = *c.stiffness;

  std::ostringstream csv;
  csv.precision(12);
  csv << "t,theta_deg,theta_dot_deg,Cr,Cr_fit,M_r,M_d\n";
  for (size_t i = 0; i < h.size(); ++i) {
    const double f = fitting::evaluate(r.a, h.theta[i], h.rate[i]);
    const auto sp = fitting::split(r.a, h.theta[i], h.rate[i]);
    csv << h.t[i] << ',' << rad2deg(h.theta[i]) << ',' << rad2deg(h.rate[i]) << ',' << h.cr[i] << ',' << f << ','
        << sp.restoring << ',' << sp.damping << '\n';
  }
  fs::create_directories(c.out);
  io::write_atomic(c.out / "fit.csv", csv.str());
  io::write_atomic(c.out / "model.json", model.dump(2) + "\n");
  json sum = {{"r2", r.r2}, {"rms", r.rms}, {"samples", r.samples}, {"condition", r.condition},
              {"coefficients", model["coefficients"]}, {"std_errors", model["std_errors"]}};
  const std::string text = sum.dump(2) + "\n";
  io::write_atomic(c.out / "summary.json", text);
  gnuplot(c.out, fit_script("fit " + c.history.filename().string()));
  return text;
}

}  // namespace wr::study
