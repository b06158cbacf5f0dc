// The one reader of model files (fitting/model_file.hpp): fit's model.json, a tuning
// study's reduced_model.json and the lag model read alike; a bad file is one
// InputError naming it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/types.hpp"
#include "fitting/model_file.hpp"

namespace wr::fitting {
namespace {

namespace fs = std::filesystem;

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("wingrock_model_file_" + name);
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const fs::path& p) {
  try {
    read_model_file(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ModelFile, ReadsFitsModelAndTheTunersReducedModelAlike) {
  const ModelFile a = read_model_file(write("fit.json", R"({"units": "rad", "coefficients": {"a1": -0.05, "a2": 0.02,
    "f1": 0.3}, "dynamics": {"inertia": 0.02, "damping": 0.0, "stiffness": 0.74}, "r2": 0.99, "samples": 400})"));
  EXPECT_EQ(a.kind, "12-term");
  EXPECT_DOUBLE_EQ(a.a[0], -0.05);
  EXPECT_DOUBLE_EQ(a.a[1], 0.02);
  EXPECT_DOUBLE_EQ(a.f[0], 0.3);
  EXPECT_EQ(a.terms, (std::vector<int>{1, 2, 13}));
  ASSERT_TRUE(a.inertia && a.stiffness);
  EXPECT_DOUBLE_EQ(*a.stiffness, 0.74);
  const ModelFile b = read_model_file(write("reduced.json", R"({"method": "equation error", "terms": [1, 2, 13],
    "a": [-0.05, 0.02, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0], "f": [0.3, 0, 0], "r2": 0.99, "samples": 400})"));
  EXPECT_EQ(b.a, a.a);
  EXPECT_EQ(b.f, a.f);
  EXPECT_EQ(b.terms, a.terms);
  EXPECT_FALSE(b.inertia);
}

TEST(ModelFile, ReadsTheLagModelWithItsSecondLagAndTheFlapsLag) {
  const fs::path p = write("lag.json", R"({"kind": "lag", "units": "rad", "coefficients": {"a1": 0.05, "a2": -0.03,
    "f1": -0.02, "f3": 0.0003}, "lag": {"tau": 0.61, "k": [1, 3], "b": [-0.18, 1.2]}, "added_inertia": 0.0004,
    "lag2": {"tau": 0.2, "b": -0.01}, "flap_lag": {"tau": 0.5, "c": -0.04}})");
  const ModelFile m = read_model_file(p);
  EXPECT_EQ(m.kind, "lag");
  const LagModel a = m.aero();
  EXPECT_DOUBLE_EQ(a.tau, 0.61);
  EXPECT_EQ(a.lag_terms, (std::vector<int>{1, 3}));
  EXPECT_DOUBLE_EQ(a.a[0], 0.05);
  EXPECT_DOUBLE_EQ(a.added_inertia, 0.0004);
  EXPECT_TRUE(a.lag2);
  EXPECT_DOUBLE_EQ(a.tau2, 0.2);
  EXPECT_DOUBLE_EQ(a.b2, -0.01);
  EXPECT_DOUBLE_EQ(a.f[0], -0.02);
  EXPECT_DOUBLE_EQ(a.f[2], 0.0003);
  EXPECT_TRUE(a.flap_lag);
  EXPECT_DOUBLE_EQ(a.flap_tau, 0.5);
  EXPECT_DOUBLE_EQ(a.flap_gain, -0.04);
  // A 12-term file is the lag model with no state.
  const LagModel q = read_model_file(write("q.json", R"({"coefficients": {"a1": 0.05, "f2": 0.01}})")).aero();
  EXPECT_EQ(q.wing_states(), 0);
  EXPECT_FALSE(q.flap_lag);
  EXPECT_DOUBLE_EQ(q.f[1], 0.01);
}

TEST(ModelFile, BadFilesAreOneLineNamingTheFile) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"notjson.json", "{ a1: "},
      {"array.json", "[1, 2]"},
      {"degrees.json", R"({"units": "deg", "coefficients": {"a1": 1}})"},
      {"unknown.json", R"({"coefficients": {"b7": 1}})"},
      {"neither.json", R"({"something": 1})"},
      {"kind.json", R"({"kind": "neural", "coefficients": {"a1": 1}})"},
      {"notau.json", R"({"kind": "lag", "coefficients": {"a1": 1}, "lag": {"k": [1], "b": [0.1]}})"},
      {"flaptau.json", R"({"kind": "lag", "coefficients": {"a1": 1}, "lag": {"tau": 1, "k": [1], "b": [0.1]},
        "flap_lag": {"tau": -1, "c": 0.1}})"},
      {"lag2b.json", R"({"kind": "lag", "coefficients": {"a1": 1}, "lag": {"tau": 1, "k": [1], "b": [0.1]},
        "lag2": {"tau": 0.5}})"},
      {"shortarray.json", R"({"a": [1, 2], "f": [0, 0, 0]})"}};
  for (const auto& [name, text] : bad) {
    const fs::path p = write(name, text);
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p.string()), std::string::npos) << name << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << name << ": " << e;
  }
  EXPECT_NE(error_of("/nonexistent/model.json").find("cannot open the model"), std::string::npos);
}

}  // namespace
}  // namespace wr::fitting
