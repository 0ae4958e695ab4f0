// `chainlab backup` on a live campaign: the copy, taken while `chainlab run` writes, opens with
// `chainlab status`, resumes with `chainlab run --db COPY`, and ends with the same lineage hash as
// the original resumed to its end; an existing target is refused without --force.
#include <csignal>

#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

TEST(BackupCommand, ACopyOfALiveCampaignResumesToTheSameLineage) {
  ProcessGuard guard;  // first: destroyed last
  ASSERT_TRUE(guard.subreaper()) << "cannot become a child subreaper";
  TempDir dir;
  WriteFile(dir.File("small.toml"), SmallConfig());
  const std::string db = dir.File("campaign.db"), copy = dir.File("copy.db");
  Process run = SpawnChainlab({"run", "--db", db, "--config", dir.File("small.toml"), "-j", "2", "-q"},
                              dir.File("run.out"), dir.File("run.err"));
  // Some of the campaign committed, not all of it.
  ASSERT_TRUE(WaitUntil([&] { return QueryInt(db, "SELECT count(*) FROM lineage").value_or(0) >= 40; }, 60s, 50ms))
      << ReadFile(dir.File("run.err"));
  RunResult backup = RunChainlab({"backup", "--db", db, "--to", copy}, 60s);
  ASSERT_EQ(backup.code(), 0) << backup.Describe();
  EXPECT_TRUE(run.Running()) << "the campaign ended before the backup: nothing was tested live";
  // The copy opens while the original is still written.
  RunResult status = RunChainlab({"status", "--db", copy}, 30s);
  ASSERT_EQ(status.code(), 0) << status.Describe();
  EXPECT_NE(status.out.find("campaign 'small'"), std::string::npos) << status.out;
  EXPECT_EQ(QueryText(copy, "PRAGMA integrity_check"), "ok");
  const long long copied_lineage = QueryInt(copy, "SELECT count(*) FROM lineage").value_or(-1);
  EXPECT_GE(copied_lineage, 40);

  // An existing target: refused (and unchanged) without --force.
  RunResult again = RunChainlab({"backup", "--db", db, "--to", copy}, 30s);
  EXPECT_EQ(again.code(), 2) << again.Describe();
  EXPECT_NE(again.err.find("exists"), std::string::npos) << again.Describe();
  EXPECT_EQ(QueryInt(copy, "SELECT count(*) FROM lineage").value_or(-1), copied_lineage);
  // Not a campaign database: refused, nothing written.
  WriteFile(dir.File("notes.txt"), "not a database\n");
  EXPECT_EQ(RunChainlab({"backup", "--db", dir.File("notes.txt"), "--to", dir.File("n.db")}, 30s).code(), 2);
  EXPECT_FALSE(FileExists(dir.File("n.db")));

  run.Signal(SIGTERM);
  auto stopped = run.Wait(60s);
  ASSERT_TRUE(stopped) << "the run did not stop on SIGTERM";
  // The original and the copy, each resumed to its end: the same decisions, the same lineage.
  const std::string original = RunForLineageHash(db, {"-j", "2", "-q"}, "8 of 8 runs done", 180s);
  const std::string resumed_copy = RunForLineageHash(copy, {"-j", "2", "-q"}, "8 of 8 runs done", 180s);
  EXPECT_FALSE(original.empty());
  EXPECT_EQ(original, resumed_copy);
  // --force replaces the copy with the finished campaign.
  RunResult forced = RunChainlab({"backup", "--db", db, "--to", copy, "--force"}, 30s);
  EXPECT_EQ(forced.code(), 0) << forced.Describe();
  EXPECT_EQ(LineageHash(copy), original);
}

}  // namespace
}  // namespace chainlab::itest
