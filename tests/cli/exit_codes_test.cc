// The exit codes of common/exit_codes.h (docs/exit-codes.md), each from the real command: 0 done, 1
// failed after starting, 2 refused before anything was written (CLI11's own codes never escape), 3 a
// refused worker, 4 a worker whose evaluators could not start, 5 a worker that gave up, 6 a damaged
// database, 130 a master stopped by a signal. And the creating step: a missing database is never a
// new campaign unless `create`, `master --create` or `run --config` asked for one.
#include <signal.h>
#include <sys/socket.h>
#include <netinet/in.h>

#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

// The subcommands of cli/main.cc; each refuses an unknown flag with 2.
const char* const kSubcommands[] = {"create", "run",  "master", "worker", "status",  "backup",
                                    "export", "grow", "forgive", "eval",  "model",   "replay",
                                    "children", "report", "keygen", "dashboard", "cost"};

class ExitCodesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
  }
  // `chainlab create` of the small campaign at `db`.
  void Create(const std::string& db) {
    RunResult created = RunChainlab({"create", "--db", db, "--config", config_}, 60s);
    ASSERT_EQ(created.code(), 0) << created.Describe();
  }
  // A master of `db` (which exists) on an ephemeral loopback port; its endpoint.
  std::string StartMaster(const std::string& db, const std::vector<std::string>& extra = {}) {
    master_ = SpawnMaster(db, "tcp://127.0.0.1:*", dir_.File("endpoint"), extra, dir_.File("master.out"),
                          dir_.File("master.err"));
    auto endpoint = WaitForEndpoint(master_, dir_.File("endpoint"), 30s);
    EXPECT_TRUE(endpoint.has_value()) << master_.Log();
    return endpoint.value_or("");
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
  Process master_;
};

TEST_F(ExitCodesTest, ZeroForDoneHelpAndVersion) {
  EXPECT_EQ(RunChainlab({"--version"}).code(), 0);
  EXPECT_EQ(RunChainlab({"--help"}).code(), 0);
  EXPECT_EQ(RunChainlab({"master", "--help"}).code(), 0);
  const RunResult created = RunChainlab({"create", "--db", dir_.File("c.db"), "--config", config_}, 60s);
  EXPECT_EQ(created.code(), 0) << created.Describe();
  EXPECT_NE(created.out.find("created campaign 'small' in " + dir_.File("c.db") + " (8 runs"), std::string::npos)
      << created.Describe();
  EXPECT_EQ(QueryInt(dir_.File("c.db"), "SELECT count(*) FROM runs"), 8);
}

TEST_F(ExitCodesTest, OneForAFailureAfterTheStartAndForACheckThatSaysNo) {
  // A port already taken: the master opened its campaign, then could not bind.
  const int holder = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(holder, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(holder, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(listen(holder, 1), 0);
  socklen_t length = sizeof address;
  ASSERT_EQ(getsockname(holder, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const std::string port = std::to_string(ntohs(address.sin_port));
  Create(dir_.File("c.db"));
  const RunResult master = RunChainlab({"master", "--db", dir_.File("c.db"), "--bind", "tcp://127.0.0.1:" + port, "-q"}, 60s);
  close(holder);
  EXPECT_EQ(master.code(), 1) << master.Describe();
  EXPECT_NE(master.err.find("cannot bind tcp://127.0.0.1:" + port), std::string::npos) << master.Describe();

  const RunResult check = RunChainlab({"worker", "--check", "--expect", "0000000000000000"}, 60s);
  EXPECT_EQ(check.code(), 1) << check.Describe();
}

TEST_F(ExitCodesTest, TwoForEveryRefusalOfTheCommandLineAndNeverCli11sOwnCodes) {
  // CLI11 gave 106 (a required flag missing), 109 (an unknown flag), 105 (out of range).
  const RunResult bare = RunChainlab({});
  EXPECT_EQ(bare.code(), 2) << bare.Describe();
  EXPECT_EQ(RunChainlab({"master", "--bogus"}).code(), 2);
  EXPECT_EQ(RunChainlab({"master", "--db", dir_.File("x.db"), "--bogus"}).code(), 2);
  EXPECT_EQ(RunChainlab({"worker", "--connect", "tcp://127.0.0.1:9", "--null-capacity", "0"}).code(), 2);
  EXPECT_EQ(RunChainlab({"master", "--db", dir_.File("x.db"), "--heartbeat-ms", "often"}).code(), 2);
  EXPECT_EQ(RunChainlab({"nosuchcommand"}).code(), 2);
  for (const char* sub : kSubcommands) {
    const RunResult r = RunChainlab({sub, "--no-such-flag"}, 30s);
    EXPECT_EQ(r.code(), 2) << sub << ": " << r.Describe();
  }
  EXPECT_EQ(RunChainlab({"worker", "--connect", "tcp://127.0.0.1:9", "--give-up-after", "soon"}).code(), 2);
  EXPECT_EQ(RunChainlab({"run", "--db", dir_.File("y.db"), "--config", config_, "--log-format", "xml"}).code(), 2);
  EXPECT_FALSE(FileExists(dir_.File("x.db")));
  EXPECT_FALSE(FileExists(dir_.File("y.db")));
}

TEST_F(ExitCodesTest, AMissingDatabaseIsRefusedByNameWithTheLineThatCreatesItAndNothingIsWritten) {
  const std::string db = dir_.File("typo.db");
  // The master (as its systemd unit and the Slurm job start it), with or without --config.
  for (const std::vector<std::string>& extra : {std::vector<std::string>{}, {"--config", config_}}) {
    std::vector<std::string> args = {"master", "--db", db, "--bind", "tcp://127.0.0.1:*", "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult master = RunChainlab(args, 30s);
    EXPECT_EQ(master.code(), 2) << master.Describe();
    EXPECT_NE(master.err.find("no database at '" + db + "'"), std::string::npos) << master.Describe();
    EXPECT_NE(master.err.find("chainlab create --db " + db + " --config "), std::string::npos) << master.Describe();
  }
  // `run --db NEW` without --config.
  const RunResult run = RunChainlab({"run", "--db", db, "-j", "1", "-q"}, 30s);
  EXPECT_EQ(run.code(), 2) << run.Describe();
  EXPECT_NE(run.err.find("chainlab run --db " + db + " --config demo"), std::string::npos) << run.Describe();
  // Nothing at all beside it: no database, no lock file, no WAL.
  for (const auto& entry : std::filesystem::directory_iterator(dir_.path())) {
    EXPECT_EQ(entry.path().filename().string().rfind("typo.db", 0), std::string::npos) << entry.path();
  }

  // The creating steps: `create` once (refused the second time, nothing written), `master --create`
  // (a later start of the same command line resumes).
  Create(db);
  const RunResult again = RunChainlab({"create", "--db", db, "--config", config_}, 30s);
  EXPECT_EQ(again.code(), 2) << again.Describe();
  EXPECT_NE(again.err.find("exists already"), std::string::npos) << again.Describe();
  const std::string fresh = dir_.File("fresh.db");
  StartMaster(fresh, {"--create", "--config", config_});
  master_.Signal(SIGTERM);
  ASSERT_TRUE(master_.Wait(30s).has_value());
  StartMaster(fresh, {"--create", "--config", config_});
  EXPECT_NE(master_.Log().find("resuming campaign 'small'"), std::string::npos) << master_.Log();
}

TEST_F(ExitCodesTest, ThreeForAWorkerTheMasterRefuses) {
  for (const char* name : {"master", "listed", "stranger"}) {
    ASSERT_EQ(RunChainlab({"keygen", "--out", dir_.File(name)}).code(), 0);
  }
  std::filesystem::create_directory(dir_.File("allowed"));  // "listed" only
  std::filesystem::copy_file(dir_.File("listed.pub"), dir_.File("allowed/listed.pub"));
  Create(dir_.File("c.db"));
  const std::string endpoint =
      StartMaster(dir_.File("c.db"), {"--curve-secret", dir_.File("master.key"), "--allow", dir_.File("allowed")});
  ASSERT_FALSE(endpoint.empty());
  const RunResult worker = RunChainlab({"worker", "--connect", endpoint, "-j", "1", "--curve-key",
                                        dir_.File("stranger.key"), "--server-public", dir_.File("master.pub")},
                                       60s);
  EXPECT_EQ(worker.code(), 3) << worker.Describe();
}

TEST_F(ExitCodesTest, FourForAWorkerWhoseEvaluatorsCannotStart) {
  const RunResult worker = RunChainlab({"worker", "--connect", "tcp://no-port-here", "-j", "2"}, 60s);
  EXPECT_EQ(worker.code(), 4) << worker.Describe();
  EXPECT_NE(worker.err.find("evaluators could not start (exit 4)"), std::string::npos) << worker.Describe();
}

TEST_F(ExitCodesTest, FiveForAWorkerThatGaveUp) {
  // A port where nothing listens: taken and released by this test.
  const int probe = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(probe, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  socklen_t length = sizeof address;
  ASSERT_EQ(getsockname(probe, reinterpret_cast<sockaddr*>(&address), &length), 0);
  close(probe);
  const std::string endpoint = "tcp://127.0.0.1:" + std::to_string(ntohs(address.sin_port));
  const RunResult worker = RunChainlab({"worker", "--connect", endpoint, "-j", "2", "--give-up-after", "2s"}, 60s);
  EXPECT_EQ(worker.code(), 5) << worker.Describe();
  EXPECT_NE(worker.err.find("gave up (exit 5): no master answered at " + endpoint + " for 2 s (--give-up-after)"),
            std::string::npos)
      << worker.Describe();
}

TEST_F(ExitCodesTest, SixForADamagedDatabase) {
  const std::string db = dir_.File("c.db");
  Create(db);
  const long long page = QueryInt(db, "SELECT rootpage FROM sqlite_schema WHERE name = 'runs'").value_or(0);
  const long long page_size = QueryInt(db, "PRAGMA page_size").value_or(0);
  ASSERT_GT(page, 1);
  ASSERT_GT(page_size, 0);
  {
    std::mt19937_64 random(37);
    std::string bytes(static_cast<std::size_t>(page_size), '\0');
    for (char& b : bytes) b = static_cast<char>(random() & 0xff);
    std::fstream file(db, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp((page - 1) * page_size);
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    ASSERT_TRUE(file.good());
  }
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"master", "--db", db, "--bind", "tcp://127.0.0.1:*", "-q"},
        {"run", "--db", db, "-j", "1", "-q"},
        {"grow", "--db", db, "--per-run", "90000"},
        {"status", "--db", db}}) {
    const RunResult r = RunChainlab(args, 60s);
    EXPECT_EQ(r.code(), 6) << args[0] << ": " << r.Describe();
    EXPECT_NE((r.out + r.err).find("is damaged"), std::string::npos) << args[0] << ": " << r.Describe();
  }
}

TEST_F(ExitCodesTest, OneHundredThirtyForAMasterStoppedBySigtermOrSighupWithoutALogFile) {
  Create(dir_.File("c.db"));
  for (int sig : {SIGTERM, SIGHUP}) {
    ASSERT_FALSE(StartMaster(dir_.File("c.db")).empty());
    master_.Signal(sig);
    auto exit = master_.Wait(30s);
    ASSERT_TRUE(exit.has_value()) << strsignal(sig);
    EXPECT_TRUE(exit->exited) << exit->Describe();
    EXPECT_EQ(exit->code, 130) << strsignal(sig) << ": " << master_.Log();
    EXPECT_NE(master_.Log().find("database committed"), std::string::npos) << master_.Log();
  }
}

}  // namespace
}  // namespace chainlab::itest
