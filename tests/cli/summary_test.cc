// Tests of cli/summary.h: the per-regime, per-trial campaign summary.
#include "cli/summary.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli/status_json.h"
#include "store/campaign.h"
#include "store/campaign_reader.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::ScratchDir;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Writes `toml` to `path` (a campaign's config file) and returns the path.
std::string WriteConfig(const std::string& path, const char* toml) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  EXPECT_NE(f, nullptr) << path;
  if (f) {
    std::fputs(toml, f);
    std::fclose(f);
  }
  return path;
}

TEST(Summary, FreshTrialsCampaignHasOneLinePerRegimeAndTrial) {
  ScratchDir dir;
  auto open = OpenOrCreateCampaign(dir.File("s.db"), std::string("trials"), {"model", "numerics"});
  ASSERT_TRUE(open.ok()) << open.status().message();
  auto summary = FormatSummary(*open.value().store);
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  const std::string& text = summary.value();
  EXPECT_TRUE(Contains(text, "campaign 'trials' (seed 2008"));
  EXPECT_TRUE(Contains(text, "0 of 28 runs done"));
  const std::vector<std::string> lines = Lines(text);
  // Title, fingerprints, column header, 14 rows, total.
  EXPECT_EQ(lines[1], "model model, numerics numerics");
  ASSERT_EQ(lines.size(), 18u) << text;
  for (int row = 0; row < 14; ++row) {
    // Regime I (quadruped) trials 1-7, then regime II (hexapod): d0 = 0, 0.5, ..., 3 m; 2 runs, none
    // done, every run still at its initial distance.
    const bool hexapod = row >= 7;
    char d0[16];
    std::snprintf(d0, sizeof d0, "%.2f", 0.5 * (row % 7));
    const std::string pattern = std::string("^") + (hexapod ? "II\\s+hexapod" : "I\\s+quadruped") + "\\s+" +
                                std::to_string(row % 7 + 1) + "\\s+" + d0 + "\\s+2\\s+0\\s+" + d0 + "\\s";
    EXPECT_TRUE(std::regex_search(lines[3 + row], std::regex(pattern))) << lines[3 + row] << "\n  vs " << pattern;
  }
  EXPECT_TRUE(Contains(lines[17], "0 of 28 runs done, 0 evaluations"));
}

TEST(Summary, AHexapodOnlyCampaignCallsItsRegimeIIAsThePaperDoes) {
  ScratchDir dir;
  const std::string toml =
      WriteConfig(dir.File("hex.toml"),
                  "[campaign]\nname = \"hex\"\nseed = 3\nregimes = [\"hexapod\"]\ninitial_distances = [0.0]\n"
                  "runs_per_trial = 1\n[budget]\nunit = \"steps\"\nper_run = 1000\n");
  auto open = OpenOrCreateCampaign(dir.File("s.db"), toml, {"model", "numerics"});
  ASSERT_TRUE(open.ok()) << open.status().message();
  auto summary = FormatSummary(*open.value().store);
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  const std::vector<std::string> lines = Lines(summary.value());
  ASSERT_GE(lines.size(), 4u) << summary.value();
  EXPECT_TRUE(std::regex_search(lines[3], std::regex("^II\\s+hexapod\\s+1\\s"))) << lines[3];
}

TEST(Summary, CountsDoneRunsAndEvaluations) {
  ScratchDir dir;
  auto open = OpenOrCreateCampaign(dir.File("s.db"), std::string("trials"), {"model", "numerics"});
  ASSERT_TRUE(open.ok()) << open.status().message();
  OpenCampaign& c = open.value();
  for (int id : {0, 15}) {
    RunState& run = c.runs[id];
    for (int i = 0; i < 3; ++i) {
      auto p = NextEvaluation(c.config, run);
      ASSERT_TRUE(p);
      EvaluationResult r;
      r.fitness = 0.1 * i;
      r.steps_simulated = 100;
      const Transition t = Apply(c.config, run, *p, r);
      c.store->RecordTransition(c.config, run, *p, r, t, "w");
    }
  }
  c.runs[15].phase = RunPhase::kDone;
  c.store->RecordRunState(c.runs[15]);
  ASSERT_TRUE(c.store->Commit().ok());
  auto summary = FormatSummary(*c.store);
  ASSERT_TRUE(summary.ok());
  EXPECT_TRUE(Contains(summary.value(), "1 of 28 runs done, 6 evaluations")) << summary.value();
}

// A config that lists its trials out of distance order ([1.0, 0.0]: the paper's trials 3 and 1):
// `chainlab status` lists them by distance, trial 1 first, in the text and in --json, each row with
// the numbers SQL has for its distance.
TEST(Summary, TrialsAreListedByDistanceWhateverTheConfigsOrder) {
  ScratchDir dir;
  const std::string toml = WriteConfig(
      dir.File("reversed.toml"),
      "[campaign]\nname = \"reversed\"\nseed = 3\nregimes = [\"quadruped\", \"hexapod\"]\n"
      "initial_distances = [1.0, 0.0]\nruns_per_trial = 3\n[budget]\nunit = \"steps\"\nper_run = 1000\n");
  const std::string db = dir.File("r.db");
  {
    auto open = OpenOrCreateCampaign(db, toml, {"model", "numerics", {}});
    ASSERT_TRUE(open.ok()) << open.status().message();
  }
  {  // Distances a campaign might have reached: each run's own, and one done run per quadruped trial
     // (a run past `initial` has a parent: a quadruped's 1672 bytes, its genes not read here).
    auto raw = Database::Open(db, Database::Mode::kReadWrite);
    ASSERT_TRUE(raw.ok()) << raw.status().message();
    ASSERT_TRUE(raw.value().Exec("UPDATE runs SET target_distance = initial_distance + 0.01 * run_id").ok());
    ASSERT_TRUE(raw.value()
                    .Exec("UPDATE runs SET status = 'done', parent_genome = zeroblob(1672) "
                          "WHERE regime = 0 AND run_index = 0")
                    .ok());
  }
  auto store = Store::Open(db, Store::Access::kReadOnly);
  ASSERT_TRUE(store.ok()) << store.status().message();
  auto summary = FormatSummary(*store.value());
  ASSERT_TRUE(summary.ok()) << summary.status().message();
  const std::vector<std::string> lines = Lines(summary.value());
  ASSERT_GE(lines.size(), 7u) << summary.value();
  auto raw = Database::Open(db, Database::Mode::kReadOnly);
  ASSERT_TRUE(raw.ok());
  // Rows 3..6: regime I's trials 1 (d = 0) and 3 (d = 1), then regime II's; best d and done from SQL.
  const char* regimes[] = {"I\\s+quadruped", "II\\s+hexapod"};
  for (int row = 0; row < 4; ++row) {
    const int regime = row / 2;
    const double d0 = row % 2 == 0 ? 0.0 : 1.0;
    Statement q = raw.value().Prepare(
        "SELECT max(target_distance), sum(status = 'done') FROM runs WHERE regime = :regime AND initial_distance = :d");
    q.Bind(":regime", regime).Bind(":d", d0);
    ASSERT_TRUE(q.Step());
    char best[16];
    std::snprintf(best, sizeof best, "%.2f", q.Real(0));
    const std::string pattern = std::string("^") + regimes[regime] + "\\s+" + (d0 == 0.0 ? "1" : "3") + "\\s+" +
                                (d0 == 0.0 ? "0.00" : "1.00") + "\\s+3\\s+" + std::to_string(q.Int(1)) + "\\s+" + best +
                                "\\s";
    EXPECT_TRUE(std::regex_search(lines[3 + row], std::regex(pattern))) << lines[3 + row] << "\n  vs " << pattern;
  }

  auto reader = CampaignReader::Open(db);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  auto j = StatusJson(*store.value(), *reader.value(), 0);
  ASSERT_TRUE(j.ok()) << j.status().message();
  const nlohmann::json& trials = j.value()["trials"];
  ASSERT_EQ(trials.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    const nlohmann::json& t = trials[k];
    EXPECT_EQ(t["regime"], static_cast<int>(k / 2));
    EXPECT_EQ(t["initial_distance"], k % 2 == 0 ? 0.0 : 1.0);
    EXPECT_EQ(t["trial"], k % 2 == 0 ? 1 : 3);  // the paper's numbers, by distance
    Statement q = raw.value().Prepare(
        "SELECT max(target_distance), count(*) FROM runs WHERE regime = :regime AND initial_distance = :d");
    q.Bind(":regime", static_cast<std::int64_t>(k / 2)).Bind(":d", t["initial_distance"].get<double>());
    ASSERT_TRUE(q.Step());
    EXPECT_EQ(t["best_distance"], q.Real(0));
    EXPECT_EQ(t["runs"], q.Int(1));
  }
}

TEST(Summary, DatabaseWithoutCampaignIsAnError) {
  ScratchDir dir;
  auto store = Store::Open(dir.File("e.db"));
  ASSERT_TRUE(store.ok());
  EXPECT_FALSE(FormatSummary(*store.value()).ok());
}

}  // namespace
}  // namespace chainlab
