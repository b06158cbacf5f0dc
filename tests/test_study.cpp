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

}  // namespace
}  // namespace wr
