// `chainlab status --json` and `--watch` as processes, beside a real `chainlab run` (master started
// with -q: everything comes from the database) and on a finished campaign, checked against SQL.
#include <cmath>
#include <csignal>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

using nlohmann::json;

class StatusCommandTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper"; }

  json StatusJson(const std::string& db) {
    RunResult r = RunChainlab({"status", "--db", db, "--json"}, 30s);
    EXPECT_EQ(r.code(), 0) << r.Describe();
    json j = json::parse(r.out, nullptr, /*allow_exceptions=*/false);
    EXPECT_TRUE(j.is_object()) << r.out;
    return j;
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
};

TEST_F(StatusCommandTest, JsonAndWatchBesideAQuietMaster) {
  // The small campaign with five times its budget: a minute or more of CPU, long enough to watch.
  std::string config = SmallConfig();
  const std::size_t at = config.find("per_run = 8000");
  ASSERT_NE(at, std::string::npos);
  config.replace(at, 14, "per_run = 40000");
  WriteFile(dir_.File("long.toml"), config);
  const std::string db = dir_.File("live.db");
  Process run = SpawnChainlab({"run", "--db", db, "--config", dir_.File("long.toml"), "-j", "2", "-q"},
                              dir_.File("run.out"), dir_.File("run.err"));
  // Three progress rows (every 5 s): a rate over ten seconds.
  ASSERT_TRUE(WaitUntil([&] { return QueryInt(db, "SELECT count(*) FROM master_progress").value_or(0) >= 3; }, 60s,
                        200ms))
      << ReadFile(dir_.File("run.err"));
  json j = StatusJson(db);
  ASSERT_TRUE(run.Running()) << "the campaign ended before it could be watched";
  EXPECT_EQ(j["runs"]["total"], 8);
  EXPECT_GT(j["runs"]["active"].get<int>(), 0);
  EXPECT_EQ(j["finished"], false);
  EXPECT_EQ(j["master"]["running"], true);
  ASSERT_TRUE(j["rate"].is_object()) << j.dump(1);
  EXPECT_GT(j["rate"]["evaluations_per_second"].get<double>(), 0);
  EXPECT_GE(j["rate"]["window_seconds"].get<double>(), 9.0);
  ASSERT_TRUE(j["eta_seconds"].is_number()) << j.dump(1);
  EXPECT_GT(j["eta_seconds"].get<double>(), 0);
  EXPECT_TRUE(j["eta"].is_string());
  EXPECT_GT(j["budget"]["spent"].get<double>(), 0);
  EXPECT_LT(j["budget"]["spent"].get<double>(), 1);
  EXPECT_EQ(j["budget"]["total"].get<double>(), 8 * 40000.0);
  ASSERT_EQ(j["workers"]["by_host"].size(), 1u) << j.dump(1);  // every loopback worker: one host
  EXPECT_EQ(j["workers"]["connected"], 2);
  EXPECT_EQ(j["workers"]["by_host"][0]["workers"], 2);
  EXPECT_TRUE(j["waiting"].is_null());
  EXPECT_TRUE(j["set_aside"].is_array());
  EXPECT_EQ(j["trials"].size(), 4u);

  // --watch: refreshes every second until SIGINT, then exits 0 at once.
  Process watch = SpawnChainlab({"status", "--db", db, "--watch", "1"}, dir_.File("watch.out"), dir_.File("watch.err"));
  ASSERT_TRUE(WaitUntil([&] { return CountOccurrences(ReadFile(dir_.File("watch.out")), "chainlab status --watch") >= 2; },
                        20s, 100ms))
      << ReadFile(dir_.File("watch.out")) << ReadFile(dir_.File("watch.err"));
  EXPECT_TRUE(watch.Running());
  watch.Signal(SIGINT);
  auto stopped = watch.Wait(3s);
  ASSERT_TRUE(stopped) << "--watch did not stop on SIGINT";
  EXPECT_TRUE(stopped->exited && stopped->code == 0) << stopped->Describe();
  const std::string shown = ReadFile(dir_.File("watch.out"));
  EXPECT_NE(shown.find("evaluations/s (last"), std::string::npos) << shown;
  EXPECT_NE(shown.find("master: running"), std::string::npos) << shown;
  EXPECT_NE(shown.find("ETA "), std::string::npos) << shown;
  // SIGTERM too; and --watch-count ends by itself.
  Process term = SpawnChainlab({"status", "--db", db, "--watch", "1"}, dir_.File("t.out"), dir_.File("t.err"));
  ASSERT_TRUE(WaitForText(dir_.File("t.out"), "chainlab status --watch", 20s));
  term.Signal(SIGTERM);
  auto termed = term.Wait(3s);
  ASSERT_TRUE(termed);
  EXPECT_TRUE(termed->exited && termed->code == 0) << termed->Describe();
  RunResult counted = RunChainlab({"status", "--db", db, "--watch", "1", "--watch-count", "2"}, 20s);
  EXPECT_EQ(counted.code(), 0) << counted.Describe();
  EXPECT_EQ(CountOccurrences(counted.out, "chainlab status --watch"), 2) << counted.out;
  EXPECT_NE(RunChainlab({"status", "--db", db, "--watch", "0"}, 20s).code(), 0);  // out of 1..3600
  RunResult bare = RunChainlab({"status", "--db", db, "--watch", "--watch-count", "1"}, 20s);  // the default, 2 s
  EXPECT_EQ(bare.code(), 0) << bare.Describe();
  EXPECT_NE(bare.out.find("chainlab status --watch: every 2 s,"), std::string::npos) << bare.out;
  // --watch --json: JSON lines, one whole object per refresh and nothing else, each of its moment.
  RunResult lines = RunChainlab({"status", "--db", db, "--watch", "1", "--watch-count", "3", "--json"}, 20s);
  EXPECT_EQ(lines.code(), 0) << lines.Describe();
  std::vector<json> objects;
  std::istringstream stream(lines.out);
  for (std::string line; std::getline(stream, line);) {
    json object = json::parse(line, nullptr, false);
    ASSERT_FALSE(object.is_discarded()) << "not one JSON object: '" << line << "'";
    objects.push_back(object);
  }
  ASSERT_EQ(objects.size(), 3u) << lines.out;
  for (const json& object : objects) {
    EXPECT_EQ(object["runs"]["total"], 8) << object.dump(1);
    EXPECT_TRUE(object["resume"].is_object()) << object.dump(1);
  }
  EXPECT_GE(objects[2]["now"].get<double>(), objects[0]["now"].get<double>() + 1.0)
      << "three refreshes a second apart are not of their own moments";

  run.Signal(SIGTERM);
  ASSERT_TRUE(run.Wait(60s)) << "the run did not stop on SIGTERM";
}

TEST_F(StatusCommandTest, AFinishedCampaignShowsNoRateAndSaysWhenItEnded) {
  WriteFile(dir_.File("small.toml"), SmallConfig());
  const std::string db = dir_.File("done.db");
  RunResult run = RunChainlab({"run", "--db", db, "--config", dir_.File("small.toml"), "-j", "2", "-q"}, 180s);
  ASSERT_EQ(run.code(), 0) << run.Describe();
  json j = StatusJson(db);
  EXPECT_EQ(j["finished"], true);
  EXPECT_TRUE(j["rate"].is_null()) << j.dump(1);
  EXPECT_EQ(j["eta_seconds"], 0.0);
  EXPECT_EQ(j["runs"]["done"], QueryInt(db, "SELECT count(*) FROM runs WHERE status = 'done'").value());
  EXPECT_EQ(j["runs"]["active"], 0);
  EXPECT_EQ(j["evaluations"], QueryInt(db, "SELECT sum(evaluations) FROM runs").value());
  EXPECT_EQ(j["budget"]["spent"], 1.0);
  EXPECT_NEAR(j["master"]["last_progress_at"].get<double>(),
              std::stod(QueryText(db, "SELECT max(at) FROM master_progress").value()), 1e-3);  // (SQLite's text: 15 digits)
  EXPECT_EQ(j["workers"]["seen"], QueryInt(db, "SELECT count(*) FROM workers").value());
  EXPECT_EQ(j["verification"]["accepted"], QueryInt(db, "SELECT sum(evaluations) FROM workers").value());
  ASSERT_EQ(j["trials"].size(), 4u);
  long long runs = 0;
  for (const json& t : j["trials"]) {
    const std::string where = " FROM runs WHERE regime = " + std::to_string(t["regime"].get<int>()) +
                              " AND initial_distance = " + std::to_string(t["initial_distance"].get<double>());
    EXPECT_EQ(t["best_cm"], QueryInt(db, "SELECT CAST(round(max(target_distance) * 100) AS INTEGER)" + where).value());
    EXPECT_EQ(t["best_cm"].get<long long>(), std::llround(t["best_distance"].get<double>() * 100));
    EXPECT_EQ(t["done"], QueryInt(db, "SELECT count(*)" + where + " AND status = 'done'").value());
    EXPECT_EQ(t["active"], 0);
    EXPECT_EQ(t["regime_name"], t["regime"] == 0 ? "I" : "II");
    runs += t["runs"].get<long long>();
  }
  EXPECT_EQ(runs, 8);

  RunResult human = RunChainlab({"status", "--db", db}, 30s);
  ASSERT_EQ(human.code(), 0) << human.Describe();
  EXPECT_NE(human.out.find("best cm"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("budget 100.0% spent | finished"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("ended: the master's last progress record"), std::string::npos) << human.out;
  EXPECT_EQ(human.out.find("evaluations/s"), std::string::npos) << human.out;
}

}  // namespace
}  // namespace chainlab::itest
