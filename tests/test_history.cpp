// The history schema: CSV written and read back, the columns it needs, its errors.
#include <gtest/gtest.h>

#include <cmath>

#include "core/io/history.hpp"
#include "core/types.hpp"

namespace wr {
namespace {

RollHistory sample(bool flaps, int n = 25) {
  RollHistory h;
  if (flaps) h.enable_flaps();
  for (int i = 0; i < n; ++i) {
    const double t = 0.01 * i;
    h.append({t, 0.3 * std::sin(3.0 * t), 0.9 * std::cos(3.0 * t), -2.7 * std::sin(3.0 * t), 1e-3 * i, 1.1 + 1e-4 * i,
              1e-3, flaps ? 0.01 * std::sin(6.7 * t) : 0.0, flaps ? 0.067 : 0.0, flaps ? -0.1 : 0.0});
  }
  return h;
}

std::string error_of(const std::string& text) {
  try {
    parse_history_csv(text, "h.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(History, CsvRoundTripKeepsTwelveDigitsOfEveryColumn) {
  for (bool flaps : {false, true}) {
    const RollHistory h = sample(flaps);
    const RollHistory r = parse_history_csv(history_csv(h), "h.csv");
    ASSERT_EQ(r.size(), h.size());
    EXPECT_EQ(r.has_flaps(), flaps);
    auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
      ASSERT_EQ(a.size(), b.size());
      for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-11 * std::max(1.0, std::abs(a[i])));
    };
    same(r.t, h.t);
    same(r.theta, h.theta);
    same(r.rate, h.rate);
    same(r.acceleration, h.acceleration);
    same(r.cr, h.cr);
    same(r.cn, h.cn);
    same(r.subiteration_drop, h.subiteration_drop);
    if (flaps) {
      same(r.flap, h.flap);
      same(r.flap_rate, h.flap_rate);
      same(r.flap_acc, h.flap_acc);
    }
  }
}

TEST(History, HeaderNamesTheColumnsInDegrees) {
  const std::string csv = history_csv(sample(true, 1));
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,theta_deg,theta_dot_deg,theta_ddot_deg,Cr,Cn,subiteration_drop,theta21_deg,theta21_dot_deg,theta21_ddot_deg");
  const RollHistory r = parse_history_csv(csv, "h.csv", 1);
  EXPECT_NEAR(rad2deg(r.theta[0]), 0.0, 1e-15);
}

TEST(History, ReadsHistoriesWithOnlyTheRequiredColumns) {
  std::string text = "t,theta_deg,theta_dot_deg,Cr\n";
  for (int i = 0; i < 20; ++i) text += std::to_string(0.1 * i) + ",1,2,0.5\n";
  const RollHistory h = parse_history_csv(text, "x");
  EXPECT_EQ(h.size(), 20u);
  EXPECT_FALSE(h.has_flaps());
  EXPECT_DOUBLE_EQ(h.theta[3], deg2rad(1.0));
  EXPECT_DOUBLE_EQ(h.acceleration[3], 0.0);
}

TEST(History, ErrorsNameTheColumnOrTheLine) {
  EXPECT_NE(error_of("t,theta_deg,Cr\n1,2,3\n").find("missing column \"theta_dot_deg\""), std::string::npos);
  std::string text = "t,theta_deg,theta_dot_deg,Cr\n";
  for (int i = 0; i < 25; ++i) text += i == 7 ? "0.7,x,1,1\n" : "0.1,1,1,1\n";
  EXPECT_NE(error_of(text).find("line 9"), std::string::npos);
  EXPECT_NE(error_of("t,theta_deg,theta_dot_deg,Cr\n0,nan,1,1\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of("t,theta_deg,theta_dot_deg,Cr\n0,1,1,1\n").find("too few rows"), std::string::npos);
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
}

TEST(History, ControlledContinuationGainsZeroFlapRowsAndWindowsKeepThem) {
  RollHistory h = sample(false, 10);
  h.enable_flaps();
  ASSERT_EQ(h.flap.size(), 10u);
  for (double f : h.flap) EXPECT_EQ(f, 0.0);
  h.append({0.2, 0, 0, 0, 0, 0, 0, 0.5, 0.1, 0.2});
  const RollHistory w = h.window(0.05, 0.2);
  EXPECT_TRUE(w.has_flaps());
  EXPECT_EQ(w.size(), w.flap.size());
  EXPECT_DOUBLE_EQ(w.flap.back(), 0.5);
  EXPECT_THROW(h.window(5.0, 6.0), InputError);
}

// One period (t = 0 .. T, its last row the first's phase) held through t_end: each
// period's rows the first's, one period on, every column; the period's end row not
// written twice; the rows reach t_end; and an integral over whole periods n times one.
TEST(History, APeriodRepeatedHoldsEveryColumnOnePeriodOn) {
  const double T = 2.0, w = 2.0 * kPi / T;
  RollHistory one;
  one.enable_flaps();
  const int n = 16;
  for (int i = 0; i <= n; ++i) {
    const double t = T * i / n;
    one.append({t, std::sin(w * t), w * std::cos(w * t), 0.0, 0.1 * std::cos(w * t), 1.0, 0.0,
                0.2 * std::sin(w * t + 1.0), 0.0, 0.0});
  }
  const RollHistory r = one.repeated(7.1);
  ASSERT_GE(r.t.back(), 7.1);
  EXPECT_LT(r.t[r.size() - 2], 7.1);
  ASSERT_TRUE(r.has_flaps());
  for (size_t i = 0; i < r.size(); ++i) {
    const size_t k = i % n;
    EXPECT_NEAR(r.t[i], one.t[k] + T * static_cast<double>(i / n), 1e-12);
    EXPECT_EQ(r.theta[i], one.theta[k]);
    EXPECT_EQ(r.cr[i], one.cr[k]);
    EXPECT_EQ(r.flap[i], one.flap[k]);
    if (i > 0) {
      EXPECT_GT(r.t[i], r.t[i - 1]);
    }
  }
  auto effort = [](const RollHistory& h, double t1) {
    double e = 0.0;
    for (size_t i = 1; i < h.size() && h.t[i] <= t1 + 1e-12; ++i)
      e += 0.5 * (h.t[i] - h.t[i - 1]) * (h.flap[i] * h.flap[i] + h.flap[i - 1] * h.flap[i - 1]);
    return e;
  };
  EXPECT_NEAR(effort(r, 3.0 * T), 3.0 * effort(one, T), 1e-12);
  RollHistory single;
  single.append({0.0});
  EXPECT_THROW(single.repeated(1.0), std::invalid_argument);
}

}  // namespace
}  // namespace wr
