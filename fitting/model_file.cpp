#include "fitting/model_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/types.hpp"

namespace wr::fitting {

namespace {

using json = nlohmann::json;

// "a3" -> 3 and "f2" -> 2 (0 when not of that form).
int index_of(const std::string& key) {
  if (key.size() < 2) return 0;
  int k = 0;
  for (size_t i = 1; i < key.size(); ++i) {
    if (key[i] < '0' || key[i] > '9') return 0;
    k = 10 * k + (key[i] - '0');
  }
  return k;
}

}  // namespace

ModelFile read_model_file(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file);
  if (!in || std::filesystem::is_directory(file)) throw InputError(name, "cannot open the model");
  std::stringstream ss;
  ss << in.rdbuf();
  json mj;
  try {
    mj = json::parse(ss.str());
  } catch (const std::exception& e) {
    throw InputError(name, std::string("not JSON: ") + InputError::one_line(e.what()));
  }
  if (!mj.is_object()) throw InputError(name, "not a model file (a JSON object expected)");
  ModelFile m;
  try {
    if (mj.value("units", std::string("rad")) != "rad") throw InputError(name, "units must be \"rad\"");
    m.kind = mj.value("kind", std::string("12-term"));
    if (m.kind != "12-term" && m.kind != "lag") throw InputError(name, "unknown model kind \"" + m.kind + "\"");
    m.method = mj.value("method", std::string());
    m.r2 = mj.value("r2", 0.0);
    m.rms = mj.value("rms", 0.0);
    m.samples = mj.value("samples", 0);
    if (mj.contains("history") && mj["history"].is_string()) m.history = mj["history"].get<std::string>();
    if (mj.contains("dynamics") && mj["dynamics"].is_object()) {
      const json& d = mj["dynamics"];
      if (d.contains("inertia")) m.inertia = d["inertia"].get<double>();
      if (d.contains("damping")) m.damping = d["damping"].get<double>();
      if (d.contains("stiffness")) m.stiffness = d["stiffness"].get<double>();
    }
    if (mj.contains("coefficients")) {  // wingrock fit: {"a1": .., "f1": ..}
      for (auto& [key, v] : mj["coefficients"].items()) {
        const int k = index_of(key);
        if (key[0] == 'a' && k >= 1 && k <= 12) {
          m.a[static_cast<size_t>(k - 1)] = v.get<double>();
          m.terms.push_back(k);
        } else if (key[0] == 'f' && k >= 1 && k <= 3) {
          m.f[static_cast<size_t>(k - 1)] = v.get<double>();
          m.terms.push_back(12 + k);
        } else {
          throw InputError(name, "unknown coefficient \"" + key + "\"");
        }
      }
    } else if (mj.contains("a") && mj.contains("f")) {  // a tuning study's reduced_model.json
      m.a = mj.at("a").get<Coefficients>();
      m.f = mj.at("f").get<FlapCoefficients>();
      if (mj.contains("terms")) m.terms = mj.at("terms").get<std::vector<int>>();
    } else {
      throw InputError(name, "no \"coefficients\" (wingrock fit) and no \"a\" and \"f\" (reduced_model.json)");
    }
    if (m.kind == "lag") {
      const json& l = mj.at("lag");
      m.lag.a = m.a;
      m.lag.tau = l.at("tau").get<double>();
      m.lag.lag_terms = l.at("k").get<std::vector<int>>();
      m.lag.b = l.at("b").get<std::vector<double>>();
      m.lag.added_inertia = mj.value("added_inertia", 0.0);
      if (m.lag.b.size() != m.lag.lag_terms.size() || !(m.lag.tau > 0.0))
        throw InputError(name, "the lag needs tau > 0 and as many b as k");
      m.lag.f = m.f;
      if (mj.contains("lag2")) {
        const json& l2 = mj.at("lag2");
        m.lag.lag2 = true;
        m.lag.tau2 = l2.at("tau").get<double>();
        m.lag.b2 = l2.at("b").get<double>();
        if (!(m.lag.tau2 > 0.0)) throw InputError(name, "the second lag needs tau > 0");
      }
      if (mj.contains("flap_lag")) {
        const json& fl = mj.at("flap_lag");
        m.lag.flap_lag = true;
        m.lag.flap_tau = fl.at("tau").get<double>();
        m.lag.flap_gain = fl.at("c").get<double>();
        if (!(m.lag.flap_tau > 0.0)) throw InputError(name, "the flap's lag needs tau > 0");
      }
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(name, std::string("not a model file: ") + InputError::one_line(e.what()));
  }
  return m;
}

LagModel ModelFile::aero() const {
  if (kind == "lag") return lag;
  LagModel m;
  m.a = a;
  m.f = f;
  return m;
}

}  // namespace wr::fitting
