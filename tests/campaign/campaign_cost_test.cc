// campaign/campaign_cost.h: a campaign's CPU hours and days from a time per step, checked against
// the arithmetic docs/config.md writes out for the paper preset.
#include "campaign/campaign_cost.h"

#include <gtest/gtest.h>

namespace chainlab {
namespace {

CampaignConfig Paper() {
  auto paper = LoadCampaignConfig("paper");
  EXPECT_TRUE(paper.ok()) << paper.status().message();
  return paper.value();
}

TEST(EstimateCost, ThePaperPresetCostsWhatDocsConfigMdComputes) {
  // docs/config.md, "The paper preset's budget": 240 M steps x 95.4 us = 6.36 CPU h per quadruped
  // run, x 166.7 us = 11.11 h per hexapod run, 700 runs of each: 12,200 CPU h; x 1.089 verified.
  const CampaignCost cost =
      EstimateCost(Paper(), {{Morphology::kQuadruped, 95.4}, {Morphology::kHexapod, 166.7}}, 63);
  ASSERT_EQ(cost.regimes.size(), 2u);
  EXPECT_EQ(cost.regimes[0].runs, 700);
  EXPECT_EQ(cost.regimes[1].runs, 700);
  EXPECT_DOUBLE_EQ(cost.regimes[0].steps, 700 * 240e6);
  EXPECT_NEAR(cost.regimes[0].cpu_hours / 700, 6.36, 0.005);
  EXPECT_NEAR(cost.regimes[1].cpu_hours / 700, 11.11, 0.005);
  EXPECT_NEAR(cost.cpu_hours, 12230, 10);
  EXPECT_DOUBLE_EQ(cost.verify_extra_share, 0.089);  // verify = adopted, the default
  EXPECT_NEAR(cost.cpu_hours_verified, cost.cpu_hours * 1.089, 1e-6);
  EXPECT_NEAR(cost.days, cost.cpu_hours_verified / 63 / 24, 1e-9);  // about 8.8 days on 63 cores
}

TEST(EstimateCost, VerificationAddsNothingWithNoneAndDoublesWithAll) {
  CampaignConfig c = Paper();
  c.scheduler.verify = VerifyPolicy::kNone;
  const std::map<Morphology, double> speed = {{Morphology::kQuadruped, 100}, {Morphology::kHexapod, 200}};
  const CampaignCost none = EstimateCost(c, speed, 1);
  EXPECT_DOUBLE_EQ(none.cpu_hours_verified, none.cpu_hours);
  c.scheduler.verify = VerifyPolicy::kAll;
  EXPECT_DOUBLE_EQ(EstimateCost(c, speed, 1).cpu_hours_verified, 2 * none.cpu_hours);
}

TEST(EstimateCost, ACpuSecondsBudgetIsItsOwnCost) {
  CampaignConfig c;
  c.regimes = {Morphology::kHexapod};
  c.initial_distances = {0.0, 1.0};
  c.runs_per_trial = 3;
  c.budget_unit = BudgetUnit::kCpuSeconds;
  c.budget_per_run = 7200;  // 2 CPU hours per run, whatever the machine
  c.scheduler.verify = VerifyPolicy::kNone;
  const CampaignCost cost = EstimateCost(c, {}, 2);
  EXPECT_EQ(cost.regimes[0].runs, 6);
  EXPECT_DOUBLE_EQ(cost.cpu_hours, 12);
  EXPECT_DOUBLE_EQ(cost.days, 0.25);
}

TEST(EstimateCost, VariantsMultiplyTheRuns) {
  auto variants = LoadCampaignConfig("variants");
  ASSERT_TRUE(variants.ok()) << variants.status().message();
  const CampaignConfig& c = variants.value();
  const CampaignCost cost = EstimateCost(c, {{Morphology::kQuadruped, 1}, {Morphology::kHexapod, 1}}, 1);
  EXPECT_EQ(cost.regimes[0].runs, c.trials() * c.variant_count() * c.runs_per_trial);
}

}  // namespace
}  // namespace chainlab
