// Tests of master/metrics_text.h: /healthz's verdict (200 only while the loop reports and the store
// commits), the evaluations' rate over a window, and the text format's families and samples.
#include "master/metrics_text.h"

#include <gtest/gtest.h>

namespace chainlab {
namespace {

MasterMetrics Fresh(double now) {
  MasterMetrics m;
  m.at_unix = now - 1;
  m.commits.last_ok_unix = now - 1.5;
  return m;
}

TEST(MetricsHealth, HealthyWhileTheLoopReportsAndTheStoreCommits) {
  const MasterMetrics m = Fresh(1000);
  const Health h = HealthOf(&m, 1000);
  EXPECT_TRUE(h.healthy) << h.reason;
}

TEST(MetricsHealth, UnhealthyBeforeTheFirstReportOrCommit) {
  EXPECT_FALSE(HealthOf(nullptr, 1000).healthy);
  MasterMetrics m = Fresh(1000);
  m.commits.last_ok_unix = 0;
  const Health h = HealthOf(&m, 1000);
  EXPECT_FALSE(h.healthy);
  EXPECT_EQ(h.reason, "the store has not committed yet");
}

TEST(MetricsHealth, UnhealthyWhenTheLoopStopsTurning) {
  const MasterMetrics m = Fresh(1000);
  const Health h = HealthOf(&m, m.at_unix + kHealthStaleSeconds + 5);
  EXPECT_FALSE(h.healthy);
  EXPECT_EQ(h.reason, "the master's loop last turned 15 s ago");
}

TEST(MetricsHealth, UnhealthyWhenTheStoreStopsCommittingWhileTheLoopTurns) {
  MasterMetrics m = Fresh(1000);
  m.commits.last_ok_unix = m.at_unix - kHealthStaleSeconds - 1;
  const Health h = HealthOf(&m, 1000);
  EXPECT_FALSE(h.healthy);
  EXPECT_EQ(h.reason, "the store last committed 11 s before the loop's last turn");
}

TEST(EvaluationRate, PerSecondOverTheWindowOnly) {
  EvaluationRate rate(60);
  EXPECT_EQ(rate.PerSecond(), 0);
  rate.Add(0, 0);
  EXPECT_EQ(rate.PerSecond(), 0);
  rate.Add(10, 100);
  EXPECT_DOUBLE_EQ(rate.PerSecond(), 10);
  // A slow first minute, then 50/s: the old samples leave the window.
  for (int t = 20; t <= 200; t += 10) rate.Add(t, 100 + (t - 10) * 50);
  EXPECT_DOUBLE_EQ(rate.PerSecond(), 50);
}

TEST(FormatPrometheus, EveryFamilyHasHelpAndTypeAndLabelsAreEscaped) {
  MasterMetrics m = Fresh(1000);
  m.campaign = "a \"quoted\" \\ name";
  m.evaluations = 1234;
  m.runs = {{"child", 3}, {"done", 5}};
  m.machines = {{"10.0.0.5", 2, 4}, {"local", 1, 1}};
  m.budget_unit = "steps";
  m.budget_spent = 50;
  m.budget_total = 200;
  m.commits.commits = 7;
  m.commits.seconds_sum = 0.25;
  const std::string text = FormatPrometheus(m, {11, 22, 3, 1}, 12.5, HealthOf(&m, 1000), "0.2.0");
  for (const char* line :
       {"# TYPE chainlab_evaluations_total counter\nchainlab_evaluations_total 1234\n",
        "chainlab_campaign_info{campaign=\"a \\\"quoted\\\" \\\\ name\",version=\"0.2.0\"} 1\n",
        "chainlab_healthy 1\n", "chainlab_runs{state=\"initial\"} 0\n", "chainlab_runs{state=\"child\"} 3\n",
        "chainlab_runs{state=\"done\"} 5\n", "chainlab_workers{machine=\"10.0.0.5\"} 2\n",
        "chainlab_worker_slots{machine=\"10.0.0.5\"} 4\n", "chainlab_workers{machine=\"local\"} 1\n",
        "chainlab_results_confirmed_total 11\n", "chainlab_results_self_confirmed_total 22\n",
        "chainlab_results_disputed_total 3\n", "chainlab_workers_cut_off 1\n",
        "# TYPE chainlab_store_commit_seconds summary\n", "chainlab_store_commit_seconds_sum 0.25\n",
        "chainlab_store_commit_seconds_count 7\n", "chainlab_budget_spent{unit=\"steps\"} 50\n",
        "chainlab_budget_spent_ratio 0.25\n", "chainlab_evaluations_per_second 12.5\n"}) {
    EXPECT_NE(text.find(line), std::string::npos) << line << "\n--- in:\n" << text;
  }
  // Every TYPE line follows its HELP line.
  for (std::size_t at = text.find("# TYPE "); at != std::string::npos; at = text.find("# TYPE ", at + 1)) {
    const std::string name = text.substr(at + 7, text.find(' ', at + 7) - at - 7);
    EXPECT_NE(text.rfind("# HELP " + name + " ", at), std::string::npos) << name;
  }
}

}  // namespace
}  // namespace chainlab
