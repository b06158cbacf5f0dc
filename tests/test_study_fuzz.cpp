// The study reader under mutation: the shipped study files, mutated (bytes, keys,
// values, types, sections; thousands of seeded cases), must each end in a valid
// parse or one InputError with a one-line message: never a crash, a hang or
// another exception.  (Run it under the asan preset too.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <toml++/toml.h>

#include "studies/study.hpp"

namespace wr {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> shipped_studies() {
  std::vector<std::string> texts;
  for (const char* dir : {"studies", "tests/data"})
    for (const auto& e : fs::directory_iterator(fs::path(WINGROCK_SOURCE_DIR) / dir))
      if (e.path().extension() == ".toml") {
        std::ifstream in(e.path());
        std::stringstream ss;
        ss << in.rdbuf();
        texts.push_back(ss.str());
      }
  return texts;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& l : v) s += l + "\n";
  return s;
}

// One mutation of the text, chosen by the generator.
std::string mutate(const std::string& text, std::mt19937& gen) {
  static const std::vector<std::string> values = {
      "0", "-1", "1e308", "-1e308", "nan", "inf", "-inf", "1e-320", "999999999999", "-2147483649", "\"\"",
      "\"x\"", "true", "false", "[]", "[1, 2]", "[\"a\"]", "{ a = 1 }", "1979-05-27", "0.5", "3", "-0.0",
      "[[1]]", "\"free-roll\"", "\"forced-roll\"", "\"cone\"", "\"subiterated\""};
  static const std::vector<std::string> keys = {"mach", "ni", "nj", "kind", "steady", "dt", "t_end", "enabled",
                                                 "checkpoints", "amplitude_deg", "cfl_ramp", "coupling", "area",
                                                 "x", "tune", "law", "nd_iterations", "checkpoint_every_steps"};
  static const std::vector<std::string> sections = {"[flow]", "[grid]", "[solver]", "[motion]", "[dynamics]",
                                                     "[flaps]", "[output]", "[tune]", "[tune.bounds]", "[x]",
                                                     "[flow.sub]", "[[flow]]", "["};
  auto pick = [&](size_t n) { return n == 0 ? size_t{0} : std::uniform_int_distribution<size_t>(0, n - 1)(gen); };
  std::string s = text;
  std::vector<std::string> ls = lines_of(s);
  if (ls.empty()) ls.push_back("");  // an emptied text still has a line to mutate
  switch (pick(8)) {
    case 0: {  // flip, insert or delete bytes
      const int n = 1 + static_cast<int>(pick(4));
      for (int k = 0; k < n && !s.empty(); ++k) {
        const size_t at = pick(s.size());
        switch (pick(3)) {
          case 0: s[at] = static_cast<char>(pick(256)); break;
          case 1: s.insert(at, 1, static_cast<char>(pick(128))); break;
          default: s.erase(at, 1);
        }
      }
      return s;
    }
    case 1:
    case 2: {  // replace a value
      const size_t l = pick(ls.size());
      const auto eq = ls[l].find('=');
      if (eq != std::string::npos) ls[l] = ls[l].substr(0, eq + 1) + " " + values[pick(values.size())];
      return join(ls);
    }
    case 3: {  // rename a key
      const size_t l = pick(ls.size());
      const auto eq = ls[l].find('=');
      if (eq != std::string::npos) ls[l] = keys[pick(keys.size())] + " " + ls[l].substr(eq);
      return join(ls);
    }
    case 4: {  // insert a section header
      ls.insert(ls.begin() + static_cast<long>(pick(ls.size() + 1)), sections[pick(sections.size())]);
      return join(ls);
    }
    case 5: {  // duplicate or delete a line
      const size_t l = pick(ls.size());
      if (pick(2)) ls.insert(ls.begin() + static_cast<long>(l), ls[l]);
      else ls.erase(ls.begin() + static_cast<long>(l));
      return join(ls);
    }
    case 6: {  // add a key with a random value in a random place
      ls.insert(ls.begin() + static_cast<long>(pick(ls.size() + 1)),
                keys[pick(keys.size())] + " = " + values[pick(values.size())]);
      return join(ls);
    }
    default:  // truncate
      return s.substr(0, pick(s.size() + 1));
  }
}

TEST(StudyFuzz, EveryMutatedStudyParsesOrFailsWithOneInputErrorLine) {
  const auto texts = shipped_studies();
  ASSERT_GE(texts.size(), 10u);
  std::mt19937 gen(20261213);
  int parsed = 0, rejected = 0;
  const int cases = 10000;
  for (int c = 0; c < cases; ++c) {
    const std::string& base = texts[static_cast<size_t>(c) % texts.size()];
    std::string text = mutate(base, gen);
    if (c % 3 == 0) text = mutate(text, gen);  // two mutations at once
    std::vector<std::string> sets;
    if (c % 7 == 0) sets.push_back(c % 2 ? "grid.ni=8" : "flow.mach=\"x\"");
    try {
      (void)study::parse(text, "fuzz", sets);
      ++parsed;
    } catch (const InputError& e) {
      ++rejected;
      const std::string what = e.what();
      ASSERT_EQ(what.find('\n'), std::string::npos) << "case " << c << ": a message of more than one line: " << what;
      ASSERT_FALSE(what.empty()) << "case " << c;
    } catch (const std::exception& e) {
      FAIL() << "case " << c << ": " << typeid(e).name() << ": " << e.what() << "\n--- text ---\n" << text;
    }
  }
  std::printf("%d cases: %d parsed, %d rejected with an InputError\n", cases, parsed, rejected);
  EXPECT_GT(parsed, cases / 20);   // the mutations leave many studies valid...
  EXPECT_GT(rejected, cases / 4);  // ...and break many
}

}  // namespace
}  // namespace wr

namespace wr {
namespace {

// The resolved study (every key with its value; studies/toml_reader.hpp) read back is
// the same study: its resolved text is a fixed point, and every key the reader asks
// for is in it, but those whose absence means something.
TEST(ResolvedStudy, ShippedStudiesResolveToAFixedPointWithEveryKey) {
  const std::set<std::string> may_be_absent = {
      "time.cycles",   "time.steps_per_cycle", "flaps.max_angle_deg", "flaps.max_rate_deg", "flaps.kp",
      "flaps.kd",      "flaps.ki",             "flaps.delay",         "flaps.lag",          "flaps.ixx1",
      "flaps.ixx2",    "flaps.m2",             "flaps.l1",            "flaps.l2",           "time.dt",
      "time.t_end",    "solver.continuation_from_deg", "solver.continuation_step_deg"};
  int checked = 0;
  for (const char* dir : {"studies", "tests/data"})
    for (const auto& e : fs::directory_iterator(fs::path(WINGROCK_SOURCE_DIR) / dir)) {
      if (e.path().extension() != ".toml") continue;
      study::Study s;
      try {
        s = study::load(e.path(), {});
      } catch (const InputError&) {
        continue;  // sweep and tuning files: read by their own verbs
      }
      SCOPED_TRACE(e.path().string());
      const study::Study again = study::parse(s.resolved, s.name, {});
      EXPECT_EQ(again.resolved, s.resolved);
      const toml::table t = toml::parse(s.resolved);
      for (const std::string& k : s.asked)
        if (!may_be_absent.count(k)) {
          EXPECT_TRUE(toml::at_path(t, k)) << k << " missing from the resolved study";
        }
      EXPECT_EQ(again.time.dt, s.time.dt);
      EXPECT_EQ(again.time.t_end, s.time.t_end);
      EXPECT_EQ(again.reference.area, s.reference.area);
      EXPECT_EQ(again.flaps.law.amplitude, s.flaps.law.amplitude);
      EXPECT_EQ(again.flaps.mass_set, s.flaps.mass_set);
      EXPECT_EQ(again.output.vortex_every, s.output.vortex_every);
      ++checked;
    }
  EXPECT_GT(checked, 20);
}

}  // namespace
}  // namespace wr
