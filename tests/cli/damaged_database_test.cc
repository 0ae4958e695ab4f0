// A damaged database is found before anything is written to it (store/integrity.h): a finished
// small campaign's database with one page of `lineage` overwritten by random bytes (as a bad disk or
// a torn copy leaves it) is refused by `run`, `master` and `grow` with an error that says it is
// damaged and how to get back, its bytes unchanged; `chainlab status` names the damage; the same
// database undamaged is not refused. And `chainlab status` says whether this chainlab can resume a
// database, naming the chainlab and model that made one it cannot.
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

// FNV-1a 64 of the file's bytes: equal before and after means nothing was written to it.
std::uint64_t Checksum(const std::string& path) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : ReadFile(path)) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Runs `sql` on `db` read-write (the test's own writes: a fingerprint rewritten).
bool ExecSql(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  bool ok = sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK &&
            sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(db);
  return ok;
}

// A page of the lineage table's b-tree: a leaf from dbstat where SQLite has it, else its root page.
long long LineagePage(const std::string& db) {
  if (auto leaf = QueryInt(db, "SELECT pageno FROM dbstat WHERE name = 'lineage' AND pagetype = 'leaf' "
                               "ORDER BY pageno LIMIT 1 OFFSET 1")) {
    return *leaf;
  }
  return QueryInt(db, "SELECT rootpage FROM sqlite_schema WHERE name = 'lineage'").value_or(0);
}

// Overwrites page `page` (1-based) of `db` with bytes from a fixed seed.
void OverwritePage(const std::string& db, long long page, long long page_size) {
  std::mt19937_64 random(20081217);
  std::string bytes(static_cast<std::size_t>(page_size), '\0');
  for (char& b : bytes) b = static_cast<char>(random() & 0xff);
  std::fstream file(db, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp((page - 1) * page_size);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(file.good());
}

class DamagedDatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
  }
  // The small campaign, finished, at `db`.
  void Finished(const std::string& db) {
    RunResult run = RunChainlab({"run", "--db", db, "--config", config_, "-j", "2", "-q"}, 240s);
    ASSERT_EQ(run.code(), 0) << run.Describe();
    ASSERT_FALSE(FileExists(db + "-wal")) << "the finished campaign left a WAL: its pages are not all in the file";
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
};

TEST_F(DamagedDatabaseTest, OnePageOfLineageOverwrittenIsRefusedByRunMasterAndGrowAndNamedByStatus) {
  const std::string db = dir_.File("campaign.db"), intact = dir_.File("intact.db");
  ASSERT_NO_FATAL_FAILURE(Finished(db));
  std::filesystem::copy_file(db, intact);
  const long long page = LineagePage(db), page_size = QueryInt(db, "PRAGMA page_size").value_or(0);
  ASSERT_GT(page, 1);
  ASSERT_GT(page_size, 0);
  ASSERT_NO_FATAL_FAILURE(OverwritePage(db, page, page_size));
  ASSERT_NE(QueryText(db, "PRAGMA integrity_check").value_or("ok"), "ok") << "the overwritten page is not damage";
  // A backup made before a migration, beside it: the error names it.
  WriteFile(db + ".schema-5.bak", "(a stand-in)");
  const std::uint64_t before = Checksum(db);
  const auto size = std::filesystem::file_size(db);

  const std::vector<std::pair<std::string, std::vector<std::string>>> writers = {
      {"run", {"run", "--db", db, "-j", "1", "-q"}},
      {"master", {"master", "--db", db, "--bind", "tcp://127.0.0.1:*", "-q"}},
      {"grow", {"grow", "--db", db, "--per-run", "16000"}}};
  for (const auto& [name, args] : writers) {
    RunResult r = RunChainlab(args, 60s);
    EXPECT_EQ(r.code(), 6) << name << ": " << r.Describe();  // kExitDamaged (docs/exit-codes.md)
    EXPECT_NE(r.err.find("is damaged (SQLite's quick_check: "), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find("nothing was written to it"), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find("chainlab backup"), std::string::npos) << name << ": " << r.err;
    EXPECT_NE(r.err.find(db + ".schema-5.bak"), std::string::npos) << name << ": " << r.err;
    EXPECT_EQ(Checksum(db), before) << name << " wrote to the damaged database";
    EXPECT_EQ(std::filesystem::file_size(db), size) << name;
  }
  EXPECT_FALSE(FileExists(db + ".schema-6.bak")) << "a backup was made of a damaged database";

  RunResult status = RunChainlab({"status", "--db", db}, 60s);
  EXPECT_EQ(status.code(), 6) << status.Describe();
  EXPECT_EQ(status.out.rfind("DAMAGED: database '" + db + "' is damaged", 0), 0u) << status.Describe();
  RunResult json = RunChainlab({"status", "--db", db, "--json"}, 60s);
  EXPECT_EQ(json.code(), 6) << json.Describe();
  if (nlohmann::json j = nlohmann::json::parse(json.out, nullptr, false); !j.is_discarded()) {
    EXPECT_EQ(j["integrity"]["checked"], true);
    EXPECT_EQ(j["integrity"]["intact"], false);
    EXPECT_FALSE(j["integrity"]["quick_check"].empty());
  } else {
    ADD_FAILURE() << "status --json of a damaged database is not one JSON object: " << json.Describe();
  }
  RunResult backup = RunChainlab({"backup", "--db", db, "--to", db + ".copy"}, 60s);
  EXPECT_EQ(backup.code(), 6) << "backup of a damaged database: " << backup.Describe();
  EXPECT_NE(backup.err.find("but the copy is damaged (SQLite's quick_check: "), std::string::npos) << backup.Describe();
  EXPECT_TRUE(FileExists(db + ".copy")) << "the copy was not kept";
  RunResult watch = RunChainlab({"status", "--db", db, "--watch", "1", "--watch-count", "2"}, 60s);
  EXPECT_EQ(watch.code(), 6) << "status --watch of a damaged database: " << watch.Describe();
  EXPECT_NE(watch.out.find("DAMAGED: database '" + db + "' is damaged"), std::string::npos) << watch.Describe();
  RunResult hash = RunChainlab({"status", "--db", db, "--lineage-hash"}, 60s);
  EXPECT_EQ(hash.code(), 6) << hash.Describe();
  EXPECT_NE(hash.err.find("is damaged"), std::string::npos) << hash.Describe();
  EXPECT_EQ(Checksum(db), before) << "status wrote to the damaged database";

  // The same campaign undamaged: not refused.
  RunResult ok_status = RunChainlab({"status", "--db", intact}, 60s);
  EXPECT_EQ(ok_status.code(), 0) << ok_status.Describe();
  EXPECT_EQ(ok_status.out.find("DAMAGED"), std::string::npos) << ok_status.out;
  EXPECT_EQ(RunChainlab({"status", "--db", intact, "--watch", "1", "--watch-count", "1"}, 60s).code(), 0);
  RunResult resumed = RunChainlab({"run", "--db", intact, "-j", "1", "-q"}, 120s);
  EXPECT_EQ(resumed.code(), 0) << resumed.Describe();
  EXPECT_NE(resumed.out.find("8 of 8 runs done"), std::string::npos) << resumed.out;
  RunResult master = RunChainlab({"master", "--db", intact, "--bind", "tcp://127.0.0.1:*", "-q"}, 60s);
  EXPECT_EQ(master.code(), 0) << master.Describe();
  RunResult grown = RunChainlab({"grow", "--db", intact, "--per-run", "16000"}, 60s);
  EXPECT_EQ(grown.code(), 0) << grown.Describe();
}

TEST_F(DamagedDatabaseTest, StatusSaysWhetherThisChainlabCanResumeIt) {
  const std::string db = dir_.File("campaign.db");
  ASSERT_NO_FATAL_FAILURE(Finished(db));
  const std::string model = QueryText(db, "SELECT model_fingerprint FROM campaign").value_or("");
  const std::string version = QueryText(db, "SELECT chainlab_version FROM campaign").value_or("");
  ASSERT_FALSE(model.empty());
  RunResult status = RunChainlab({"status", "--db", db}, 60s);
  ASSERT_EQ(status.code(), 0) << status.Describe();
  EXPECT_NE(status.out.find("resume: this chainlab (" + version + ", model " + model + ") can resume it\n"),
            std::string::npos)
      << status.out;

  // Made by another chainlab, of another robot model (as an older build's database reads).
  ASSERT_TRUE(ExecSql(db, "UPDATE campaign SET model_fingerprint = '00000000000000aa', chainlab_version = '0.1.9'; "
                          "UPDATE variants SET model_fingerprint = '00000000000000aa'"));
  status = RunChainlab({"status", "--db", db}, 60s);
  ASSERT_EQ(status.code(), 0) << status.Describe();
  EXPECT_NE(status.out.find("resume: this chainlab (" + version + ", model " + model +
                            ") cannot resume it: made by chainlab 0.1.9 with robot model 00000000000000aa"),
            std::string::npos)
      << status.out;
  RunResult json = RunChainlab({"status", "--db", db, "--json"}, 60s);
  ASSERT_EQ(json.code(), 0) << json.Describe();
  const nlohmann::json j = nlohmann::json::parse(json.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << json.out;
  EXPECT_EQ(j["resume"]["possible"], false);
  EXPECT_EQ(j["resume"]["made_by"]["chainlab_version"], "0.1.9");
  EXPECT_EQ(j["resume"]["made_by"]["model"], "00000000000000aa");
  EXPECT_EQ(j["resume"]["this"]["model"], model);
  EXPECT_EQ(j["integrity"]["intact"], true);
  // The verdict is the one `run` takes: it refuses to resume it, for the same reason.
  RunResult run = RunChainlab({"run", "--db", db, "-j", "1", "-q"}, 60s);
  EXPECT_EQ(run.code(), 2) << run.Describe();
  const std::string reason = j["resume"]["reason"].get<std::string>();
  EXPECT_NE(run.err.find(reason), std::string::npos) << run.err << "\nstatus said: " << reason;
}

}  // namespace
}  // namespace chainlab::itest
