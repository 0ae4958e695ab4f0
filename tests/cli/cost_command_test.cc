// `chainlab cost`: this machine's measured time per step, and the campaign's CPU hours and days
// from it, as a user reads them (the arithmetic itself: tests/campaign/campaign_cost_test.cc).
#include <algorithm>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

// The number after `key` in `text` (commas dropped), or -1.
double NumberAfter(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) return -1;
  std::string digits = m[1].str();
  digits.erase(std::remove(digits.begin(), digits.end(), ','), digits.end());
  return std::stod(digits);
}

TEST(CostCommand, TheTrialsPresetsHoursFollowFromTheMeasuredStepTimes) {
  RunResult r = RunChainlab({"cost", "--config", "trials", "--seconds", "0.3", "--cores", "4"}, 120s);
  ASSERT_EQ(r.code(), 0) << r.Describe();
  const double quad = NumberAfter(r.out, R"(quadruped\s+([0-9.]+) us per step)");
  const double hex = NumberAfter(r.out, R"(hexapod\s+([0-9.]+) us per step)");
  for (double us : {quad, hex}) {
    ASSERT_GT(us, 1) << r.out;  // a real simulation: tens to hundreds of us per step
    ASSERT_LT(us, 5000) << r.out;
  }
  // trials: as many quadruped runs as hexapod runs, each of the printed budget.
  const double runs = NumberAfter(r.out, R"(budget: ([0-9,]+) runs)");
  const double per_run = NumberAfter(r.out, R"(runs x ([0-9,]+) steps per run)");
  ASSERT_GT(runs, 0) << r.out;
  const double hours = NumberAfter(r.out, R"(CPU time: ([0-9.,]+) h of evaluations)");
  // The printed us are rounded to 0.1 and the hours to 0.01.
  EXPECT_NEAR(hours, runs / 2 * per_run * (quad + hex) * 1e-6 / 3600, runs * per_run * 0.1e-6 / 3600 + 0.01) << r.out;
  EXPECT_NE(r.out.find("verify = adopted (+8.9% evaluations"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("on 4 cores: "), std::string::npos) << r.out;
}

TEST(CostCommand, ABadConfigIsAnErrorNamingIt) {
  RunResult r = RunChainlab({"cost", "--config", "/nonexistent/campaign.toml"}, 30s);
  EXPECT_EQ(r.code(), 2) << r.Describe();
  EXPECT_NE(r.err.find("/nonexistent/campaign.toml"), std::string::npos) << r.Describe();
}

}  // namespace
}  // namespace chainlab::itest
