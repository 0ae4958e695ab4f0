// Tests of master/progress.h: the progress line's parts, with and without speculation and cut-offs.
#include "master/progress.h"

#include <gtest/gtest.h>

namespace chainlab {
namespace {

ProgressSnapshot Running() {
  ProgressSnapshot p;
  p.active_runs = 3;
  p.done_runs = 1;
  p.applied = 400;
  p.elapsed_seconds = 10;
  p.workers = 2;
  p.slots = 2;
  p.budget_share = 0.412;
  p.eta_seconds = 291;
  return p;
}

TEST(FormatProgressLine, SaysRunsRateWorkersBudgetAndEta) {
  EXPECT_EQ(
      FormatProgressLine(Running()),
      "[master] runs: 3 active, 1 done | 400 evaluations (40.0/s) | 2 workers, 2 slots | budget 41.2% | ETA 4 min 51 s");
}

TEST(FormatProgressLine, AnUnknownEtaIsAQuestionMark) {
  ProgressSnapshot p = Running();
  p.eta_seconds = -1;
  EXPECT_NE(FormatProgressLine(p).find("ETA ?"), std::string::npos);
}

TEST(FormatProgressLine, AWaitReplacesTheEtaAndSaysWhatItWaitsFor) {
  ProgressSnapshot p = Running();
  p.waiting = "1 run waits for a worker other than a:1/0 to confirm its answer (run 3, since 10:42:03)";
  const std::string line = FormatProgressLine(p);
  EXPECT_EQ(line.find("ETA 4 min 51 s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA - (waiting)"), std::string::npos) << line;
  EXPECT_NE(line.find(" | WAITING: 1 run waits for a worker other than a:1/0 to confirm its answer (run 3, since "
                      "10:42:03)"),
            std::string::npos)
      << line;
}

TEST(FormatProgressLine, SpeculationSaysHowMuchWasUseful) {
  ProgressSnapshot p = Running();
  p.speculation_limit = 4;
  p.speculative_applied = 71;
  p.speculative_wasted = 29;
  EXPECT_NE(FormatProgressLine(p).find(" | speculation 4: 71% useful"), std::string::npos) << FormatProgressLine(p);
}

TEST(FormatProgressLine, CutOffWorkersAreCounted) {
  ProgressSnapshot p = Running();
  p.cut_off = 1;
  p.disagreements = 1;
  EXPECT_NE(FormatProgressLine(p).find(" | 1 worker cut off (1 disagreement)"), std::string::npos)
      << FormatProgressLine(p);
}

TEST(FormatProgressLine, ConfirmationsSayWhetherTwoMachinesOrOneConfirmed) {
  ProgressSnapshot p = Running();
  EXPECT_EQ(FormatProgressLine(p).find("confirmed"), std::string::npos) << "nothing confirmed yet";
  p.self_confirmed = 3;
  EXPECT_NE(FormatProgressLine(p).find(" | self-confirmed (one machine): 3"), std::string::npos) << FormatProgressLine(p);
  EXPECT_EQ(FormatProgressLine(p).find("by 2 machines"), std::string::npos) << FormatProgressLine(p);
  p.confirmed = 12;
  EXPECT_NE(FormatProgressLine(p).find(" | confirmed by 2 machines: 12"), std::string::npos) << FormatProgressLine(p);
}

}  // namespace
}  // namespace chainlab
