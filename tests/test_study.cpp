// Study files: typed options, overrides, and one clear error per bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <cstdlib>

#include "studies/study.hpp"
#include "studies/study_files.hpp"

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

namespace fs = std::filesystem;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string load_error(const fs::path& p) {
  try {
    study::load(p, {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// base = "...": resolved relative to the study's own folder, chains merged table by
// table with the nearer file winning, lists replaced whole, `--set` over all of them,
// and the resolved study the flattened result (no `base` left in it).
TEST(StudyFiles, BasesChainAndOverrideTableByTable) {
  const fs::path d = fs::temp_directory_path() / ("wingrock_base_" + std::to_string(::getpid()));
  fs::remove_all(d);
  write(d / "common" / "wing.toml", "[geometry]\nsweep_deg = 76.0\nthickness_ratio = 0.03\n[grid]\nni = 32\nnj = 24\n"
                                    "[output]\nsnapshots = [1.0, 2.0]\n");
  write(d / "common" / "flow.toml", "base = \"wing.toml\"\n[flow]\nmach = 2.0\nalpha_deg = 20.0\n[grid]\nni = 40\n");
  write(d / "run" / "study.toml", "base = \"../common/flow.toml\"\n[flow]\nalpha_deg = 25.0\n"
                                   "[solver]\nsteady = false\n[time]\nt_end = 3.0\n[output]\nsnapshots = [3.0]\n");
  const study::Study s = study::load(d / "run" / "study.toml", {"grid.nj=30"});
  EXPECT_DOUBLE_EQ(s.geometry.sweep_deg, 76.0);       // from the base's base
  EXPECT_DOUBLE_EQ(s.geometry.thickness_ratio, 0.03);
  EXPECT_DOUBLE_EQ(s.flow.mach, 2.0);                 // from the base
  EXPECT_DOUBLE_EQ(s.flow.alpha_deg, 25.0);           // the study's own
  EXPECT_EQ(s.grid.ni, 40);                           // the nearer base wins
  EXPECT_EQ(s.grid.nj, 30);                           // --set over all
  ASSERT_EQ(s.output.snapshots.size(), 1u);           // a list replaced whole
  EXPECT_DOUBLE_EQ(s.output.snapshots[0], 3.0);
  EXPECT_EQ(s.resolved.find("base"), std::string::npos);
  const study::Study again = study::parse(s.resolved, "again", {});
  EXPECT_EQ(again.resolved, s.resolved);
  // A file without a base reads as its own text.
  EXPECT_EQ(study::read_study(d / "common" / "wing.toml"),
            "[geometry]\nsweep_deg = 76.0\nthickness_ratio = 0.03\n[grid]\nni = 32\nnj = 24\n[output]\nsnapshots = [1.0, 2.0]\n");
  fs::remove_all(d);
}

TEST(StudyFiles, ABadBaseIsOneLineNamingTheFile) {
  const fs::path d = fs::temp_directory_path() / ("wingrock_base_bad_" + std::to_string(::getpid()));
  fs::remove_all(d);
  write(d / "a.toml", "base = \"b.toml\"\n[flow]\nmach = 2.0\n");
  write(d / "b.toml", "base = \"c.toml\"\n");
  write(d / "c.toml", "base = \"a.toml\"\n");
  const std::string cycle = load_error(d / "a.toml");
  EXPECT_NE(cycle.find("cycle: a.toml -> b.toml -> c.toml -> a.toml"), std::string::npos) << cycle;
  write(d / "self.toml", "base = \"self.toml\"\n");
  EXPECT_NE(load_error(d / "self.toml").find("cycle: self.toml -> self.toml"), std::string::npos);
  write(d / "missing.toml", "base = \"nowhere.toml\"\n");
  const std::string missing = load_error(d / "missing.toml");
  EXPECT_NE(missing.find("nowhere.toml"), std::string::npos) << missing;
  EXPECT_NE(missing.find("cannot open the base study"), std::string::npos) << missing;
  write(d / "number.toml", "base = 3\n");
  EXPECT_NE(load_error(d / "number.toml").find("base: must name a study file"), std::string::npos);
  write(d / "syntax.toml", "base = \"broken.toml\"\n");
  write(d / "broken.toml", "[flow\nmach = 2\n");
  const std::string syntax = load_error(d / "syntax.toml");
  EXPECT_NE(syntax.find("broken.toml: line 1"), std::string::npos) << syntax;
  write(d / "unknown.toml", "base = \"typo.toml\"\n");
  write(d / "typo.toml", "[flow]\nmatch = 2\n");
  EXPECT_NE(load_error(d / "unknown.toml").find("flow.match: unknown key"), std::string::npos);
  for (const std::string& e : {cycle, missing, syntax}) EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  fs::remove_all(d);
}

// Shipped studies by name: WINGROCK_STUDIES first; a path or a name with an
// extension is taken as it is; a name not shipped is an error naming the folder.
TEST(StudyFiles, ShippedStudiesAreFoundByName) {
  const fs::path d = fs::temp_directory_path() / ("wingrock_shipped_" + std::to_string(::getpid()));
  fs::remove_all(d);
  write(d / "mine.toml", "[flow]\nmach = 2.0\n");
  ::setenv("WINGROCK_STUDIES", d.c_str(), 1);
  EXPECT_EQ(study::find_study("mine"), d / "mine.toml");
  EXPECT_EQ(study::find_study("elsewhere/mine.toml"), fs::path("elsewhere/mine.toml"));
  try {
    study::find_study("absent");
    ADD_FAILURE() << "an absent study was found";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(d.string()), std::string::npos) << e.what();
  }
  ::unsetenv("WINGROCK_STUDIES");
  fs::remove_all(d);
}

// Renamed keys: the new name in its unit; the old one read, converted, with a note;
// both at once refused naming the old one.
TEST(Study, RenamedKeysKeepTheirOldNamesForOneRelease) {
  const auto s = study::parse(kGood, "t", {"motion.roll_rate_deg=18.0", "output.checkpoint_every_s=90"});
  EXPECT_NEAR(s.motion.roll_rate, deg2rad(18.0), 1e-15);
  EXPECT_DOUBLE_EQ(s.output.checkpoint_every_s, 90.0);
  EXPECT_TRUE(s.notes.empty());
  const auto old = study::parse(kGood, "t", {"motion.roll_rate=0.5", "output.checkpoint_every_minutes=1.5"});
  EXPECT_DOUBLE_EQ(old.motion.roll_rate, 0.5);
  EXPECT_DOUBLE_EQ(old.output.checkpoint_every_s, 90.0);
  ASSERT_EQ(old.notes.size(), 2u);
  EXPECT_NE(old.notes[0].find("motion.roll_rate_deg"), std::string::npos) << old.notes[0];
  EXPECT_NE(old.notes[1].find("output.checkpoint_every_s"), std::string::npos) << old.notes[1];
  EXPECT_NE(error_of(kGood, {"motion.roll_rate=0.5", "motion.roll_rate_deg=3"}).find("motion.roll_rate:"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"motion.roll_rate_deg=600"}).find("motion.roll_rate_deg"), std::string::npos);
  // The resolved study of the new names reads back to the same study.
  const auto again = study::parse(s.resolved, "again", {});
  EXPECT_EQ(again.motion.roll_rate, s.motion.roll_rate);
  EXPECT_EQ(again.resolved, s.resolved);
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
  // The sweeps in single precision: the diagonal form's alone.
  EXPECT_EQ(s.solver.sweep_precision, SweepPrecision::double_precision);
  EXPECT_EQ(
      study::parse(kGood, "t", {"solver.factorization=diagonal", "solver.sweep_precision=single"})
          .solver.sweep_precision,
      SweepPrecision::single_precision);
  EXPECT_NE(error_of(kGood, {"solver.sweep_precision=single"})
                .find("solver.sweep_precision: \"single\" applies to the diagonal form only"),
            std::string::npos);
  EXPECT_NE(error_of(kGood, {"solver.factorization=diagonal", "solver.sweep_precision=half"})
                .find("solver.sweep_precision"),
            std::string::npos);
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
