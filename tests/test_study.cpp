// Study files: typed options, overrides, and one clear error per bad input.
#include <gtest/gtest.h>

#include "studies/study.hpp"

namespace wr {
namespace {

const char* kGood = R"(
[case]
mode = "conical"
[geometry]
body = "delta"
[flow]
mach = 1.4
alpha_deg = 35.0
[grid]
ni = 32
nj = 24
)";

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    study::parse(text, "t", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Study, ParsesTypedOptionsAndOverrides) {
  const auto s = study::parse(kGood, "t", {"flow.mach=2.0", "grid.ni=40", "motion.kind=forced-roll",
                                           "motion.frequency=2.0", "solver.steady=false"});
  EXPECT_DOUBLE_EQ(s.flow.mach, 2.0);
  EXPECT_EQ(s.grid.ni, 40);
  EXPECT_EQ(s.motion.kind, study::MotionKind::forced_roll);
  EXPECT_FALSE(s.solver.steady);
  EXPECT_DOUBLE_EQ(s.reference.area, s.geometry.planform_area());
}

TEST(Study, ErrorsNameTheKeyAndValue) {
  EXPECT_NE(error_of(std::string(kGood) + "[flow2]\nx = 1\n").find("flow2.x: unknown key"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"grid.nii=3"}).find("grid.nii: unknown key"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"grid.ni=-4"}).find("grid.ni"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"grid.ni=-4"}).find("-4"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"flow.mach=0"}).find("flow.mach"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"flow.mach=\"fast\""}).find("flow.mach: expected a number"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"geometry.body=\"sphere\""}).find("geometry.body"), std::string::npos);
  EXPECT_NE(error_of("[flow\nmach = 2").find("line"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"motion.kind=spin"}).find("motion.kind"), std::string::npos);
}

TEST(Study, ChoicesBecomeEnumsAndNewKeysAreRead) {
  const auto s = study::parse(kGood, "t",
                              {"motion.kind=free-roll", "solver.steady=false", "dynamics.coupling=subiterated",
                               "flaps.nd_iterations=7", "solver.martinelli_exponent=0.25",
                               "output.checkpoint_every_steps=100"});
  EXPECT_EQ(s.dynamics.coupling, Coupling::subiterated);
  EXPECT_EQ(s.flaps.deformation.max_iterations, 7);
  EXPECT_DOUBLE_EQ(s.solver.martinelli_exponent, 0.25);
  EXPECT_EQ(s.output.checkpoint_every_steps, 100);
  EXPECT_EQ(s.solver.factorization, FactorizationKind::block);
  EXPECT_EQ(study::parse(kGood, "t", {"solver.factorization=diagonal"}).solver.factorization,
            FactorizationKind::diagonal);
  EXPECT_NE(error_of(kGood, {"solver.factorization=lu"}).find("solver.factorization"), std::string::npos);
  EXPECT_EQ(study::parse(kGood, "t", {"solver.scheme=jst"}).solver.scheme, FluxScheme::central);
  EXPECT_EQ(study::parse(kGood, "t", {"solver.scheme=upwind"}).solver.scheme, FluxScheme::upwind);
  EXPECT_NE(error_of(kGood, {"solver.cfl_ramp=-3"}).find("solver.cfl_ramp"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"solver.implicit_dissipation=20"}).find("20"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"flaps.enabled=true", "solver.steady=false", "flaps.nd_iterations=0"}).find("flaps.nd_iterations"),
            std::string::npos);
}

TEST(TomlReader, DottedKeysOverridesAndUnknownNestedKeys) {
  study::TomlReader r("[tune]\nt0 = 1.0\n[tune.bounds]\nfrequency = [3.0, 9.0]\n", "t");
  r.set("tune.bounds.amplitude_deg=[-1, 1]");
  r.set("tune.weights.rms=2");
  std::vector<double> f, a;
  double t0 = 0.0, rms = 0.0;
  EXPECT_TRUE(r.number("tune.t0", t0));
  EXPECT_TRUE(r.numbers("tune.bounds.frequency", f, 2));
  EXPECT_TRUE(r.numbers("tune.bounds.amplitude_deg", a, 2));
  EXPECT_TRUE(r.number("tune.weights.rms", rms));
  EXPECT_DOUBLE_EQ(t0, 1.0);
  EXPECT_DOUBLE_EQ(a[0], -1.0);
  EXPECT_DOUBLE_EQ(rms, 2.0);
  EXPECT_NO_THROW(r.reject_unknown());
  r.set("tune.bounds.speed=3");
  try {
    r.reject_unknown();
    FAIL() << "an unknown nested key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "tune.bounds.speed");
  }
  std::vector<double> wrong;
  EXPECT_THROW(r.numbers("tune.t0", wrong), InputError);  // a number, not a list
  EXPECT_THROW(r.set("nodot=1"), InputError);
}

TEST(TomlReader, ARunRejectsATuneSectionThatATuningStudyAccepts) {
  const std::string text = std::string(kGood) + "[tune]\nt0 = 1.0\n";
  EXPECT_NE(error_of(text).find("tune.t0: unknown key"), std::string::npos);
  study::TomlReader r(text, "t");
  EXPECT_NO_THROW(study::parse(r, "t", /*tune_allowed=*/true));
}

}  // namespace
}  // namespace wr
