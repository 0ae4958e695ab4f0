// Tests of cli/campaign_progress.h on made-up snapshots: the rate and ETA only while the master
// runs, never a stale rate, when it ended, the workers per host.
#include "cli/campaign_progress.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;

CampaignSnapshot Snapshot(std::int64_t runs, std::int64_t done, double used) {
  CampaignSnapshot s;
  auto layout = std::make_shared<CampaignLayout>();
  auto config = ParseCampaignConfig("[campaign]\nname = \"p\"\nseed = 1\nregimes = [\"quadruped\"]\ninitial_distances = "
                                    "[0.0]\nruns_per_trial = 4\n[budget]\nunit = \"steps\"\nper_run = 1000\n",
                                    "test");
  EXPECT_TRUE(config.ok()) << config.status().message();
  if (config.ok()) layout->config = config.value();
  s.layout = layout;
  s.totals.runs = runs;
  s.totals.done = done;
  s.totals.budget_used = used;
  return s;
}

constexpr double kNow = 1.8e9;

TEST(CampaignProgress, RateAndEtaWhileTheMasterRuns) {
  CampaignSnapshot s = Snapshot(4, 1, 1000);
  s.last_progress = ProgressPoint{kNow - 2, 600, 1000, 10};
  s.window_progress = ProgressPoint{kNow - 62, 0, 400, 4};  // 600 evaluations and 600 steps in 60 s
  s.workers = {{"h1:1/0", "h1", 1, 2, false, 0, kNow - 3, 5, "ok"}, {"h1:1/1", "h1", 1, 2, false, 0, kNow - 3, 7, "ok"},
               {"h2:9/0", "h2", 9, 1, false, 0, kNow - 1, 1, "ok"},
               {"h3:4/0", "h3", 4, 1, false, 0, kNow - 300, 1, "ok"}};  // gone
  const CampaignProgress p = ProgressOf(s, kNow);
  EXPECT_DOUBLE_EQ(p.budget_share, 0.25);
  EXPECT_TRUE(p.master_running);
  ASSERT_TRUE(p.rate);
  EXPECT_DOUBLE_EQ(p.rate->evaluations_per_second, 10.0);
  EXPECT_DOUBLE_EQ(p.rate->budget_per_second, 10.0);
  ASSERT_TRUE(p.eta_seconds);
  EXPECT_DOUBLE_EQ(*p.eta_seconds, 300.0);  // 3000 steps left at 10 steps/s
  ASSERT_EQ(p.hosts.size(), 2u);
  EXPECT_EQ(p.hosts[0].host, "h1");
  EXPECT_EQ(p.hosts[0].workers, 2);
  EXPECT_EQ(p.hosts[0].slots, 4);
  EXPECT_EQ(p.workers, 3);
  const std::string text = FormatProgressLines(p, kNow);
  EXPECT_TRUE(Contains(text, "budget 25.0% spent | 10.0 evaluations/s (last 1 min) | ETA 5 min")) << text;
  EXPECT_TRUE(Contains(text, "workers connected: 3 (5 slots): h1 2 (4 slots) h2 1 (1 slots)")) << text;
}

TEST(CampaignProgress, AStoppedMasterHasNoRateAndNoEta) {
  CampaignSnapshot s = Snapshot(4, 1, 1000);
  s.last_progress = ProgressPoint{kNow - 240, 600, 1000, 10};  // four minutes ago
  s.window_progress = ProgressPoint{kNow - 300, 0, 400, 4};
  const CampaignProgress p = ProgressOf(s, kNow);
  EXPECT_FALSE(p.master_running);
  EXPECT_FALSE(p.rate);
  EXPECT_FALSE(p.eta_seconds);
  const std::string text = FormatProgressLines(p, kNow);
  EXPECT_TRUE(Contains(text, "ETA unknown")) << text;
  EXPECT_TRUE(Contains(text, "master: not running since")) << text;
  EXPECT_TRUE(Contains(text, "(4 min ago; no rate, no ETA)")) << text;
  EXPECT_FALSE(Contains(text, "evaluations/s")) << text;
}

TEST(CampaignProgress, AFinishedCampaignSaysWhenItEndedAndNeverARate) {
  CampaignSnapshot s = Snapshot(4, 4, 4000);
  s.last_progress = ProgressPoint{kNow - 5, 600, 4000, 10};  // even just after its last row
  s.window_progress = ProgressPoint{kNow - 65, 0, 400, 4};
  const CampaignProgress p = ProgressOf(s, kNow);
  EXPECT_TRUE(p.finished);
  EXPECT_FALSE(p.rate);
  ASSERT_TRUE(p.eta_seconds);
  EXPECT_EQ(*p.eta_seconds, 0.0);
  const std::string text = FormatProgressLines(p, kNow);
  EXPECT_TRUE(Contains(text, "budget 100.0% spent | finished\n")) << text;
  EXPECT_TRUE(Contains(text, "ended: the master's last progress record")) << text;
  EXPECT_TRUE(Contains(text, "(5 s ago)")) << text;
}

TEST(CampaignProgress, NoProgressRowsSaySo) {
  const CampaignProgress p = ProgressOf(Snapshot(4, 0, 0), kNow);
  EXPECT_FALSE(p.last_progress_at);
  EXPECT_FALSE(p.rate);
  EXPECT_TRUE(Contains(FormatProgressLines(p, kNow), "master: no progress record"));
}

}  // namespace
}  // namespace chainlab
