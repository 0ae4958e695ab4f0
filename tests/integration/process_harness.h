// Helpers for the tests that run `chainlab` (CHAINLAB_BINARY) as real processes (tests/integration,
// and the command tests of tests/worker): starting chainlab, its master and its campaigns, reading
// their databases read-only; on top of the process tools of process_tools.h.
#pragma once

#include <sqlite3.h>
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "tests/integration/process_tools.h"

#ifndef CHAINLAB_BINARY
#error "CHAINLAB_BINARY must be defined (the path of the chainlab executable)"
#endif
#ifndef CHAINLAB_SMALL_CONFIG
#error "CHAINLAB_SMALL_CONFIG must be defined (the path of tests/integration/small.toml)"
#endif

namespace chainlab::itest {

// ---------------------------------------------------------------------------------------------
// chainlab

inline std::vector<std::string> ChainlabArgs(std::vector<std::string> args) {
  args.insert(args.begin(), CHAINLAB_BINARY);
  return args;
}

// Starts `chainlab <args>` in the background.
inline Process SpawnChainlab(const std::vector<std::string>& args, const std::string& out_path,
                             const std::string& err_path) {
  return Process(ChainlabArgs(args), out_path, err_path);
}

struct RunResult {
  Exit exit;
  bool timed_out = false;  // killed after `timeout`
  double seconds = 0;
  std::string out, err;
  int code() const { return exit.exited ? exit.code : -1; }
  std::string Describe() const {
    return (timed_out ? std::string("TIMED OUT; ") : std::string()) + exit.Describe() + "\n--- stdout:\n" + out +
           "\n--- stderr (tail):\n" + (err.size() > 4000 ? "..." + err.substr(err.size() - 4000) : err);
  }
};

// Runs `chainlab <args>` to its end (SIGKILLed after `timeout`), capturing stdout and stderr.
inline RunResult RunChainlab(const std::vector<std::string>& args, milliseconds timeout = 60s) {
  TempDir dir;
  const Clock::time_point start = Clock::now();
  Process process = SpawnChainlab(args, dir.File("stdout"), dir.File("stderr"));
  RunResult result;
  if (auto exit = process.Wait(timeout)) {
    result.exit = *exit;
  } else {
    result.timed_out = true;
    process.Kill();
    if (process.exit()) result.exit = *process.exit();
  }
  result.seconds = SecondsSince(start);
  result.out = ReadFile(dir.File("stdout"));
  result.err = ReadFile(dir.File("stderr"));
  return result;
}

// The numerics fingerprint a `chainlab` process computes on this machine (`chainlab worker --check`):
// the one a campaign created here records, so the one a test's raw peer must say in its hello. (The
// test process itself is not pinned: worker/numerics_fingerprint.h computed here could differ.)
inline std::string ChainlabNumerics() {
  static const std::string numerics = [] {
    const RunResult check = RunChainlab({"worker", "--check"});
    const std::string key = "numerics fingerprint ";
    const std::size_t at = check.out.find(key);
    if (check.code() != 0 || at == std::string::npos) return std::string("(worker --check failed)");
    return check.out.substr(at + key.size(), 16);
  }();
  return numerics;
}

// Starts `chainlab master --db DB --bind BIND --endpoint-file FILE -q --heartbeat-ms 200 EXTRA...`,
// removing a stale endpoint file first (WaitForEndpoint then sees this master's).
inline Process SpawnMaster(const std::string& db, const std::string& bind, const std::string& endpoint_file,
                           const std::vector<std::string>& extra, const std::string& out_path,
                           const std::string& err_path) {
  std::vector<std::string> args = {"master",          "--db",        db,   "--bind",         bind,
                                   "--endpoint-file", endpoint_file, "-q", "--heartbeat-ms", "200"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::error_code ignored;
  std::filesystem::remove(endpoint_file, ignored);
  return SpawnChainlab(args, out_path, err_path);
}

// Waits for a master's --endpoint-file (written whole, by rename) while the master runs.
inline std::optional<std::string> WaitForEndpoint(Process& master, const std::string& path,
                                                  milliseconds timeout = 15s) {
  std::string endpoint;
  WaitUntil(
      [&] {
        const std::string text = ReadFile(path);
        if (!text.empty() && text.back() == '\n') endpoint = Trim(text);
        return !endpoint.empty() || !master.Running();
      },
      timeout, 20ms);
  if (endpoint.empty()) return std::nullopt;
  return endpoint;
}

// The part of an evaluator's worker id ("host:pid/index") that names its process: ":pid/".
inline std::string PidInWorkerId(pid_t pid) {
  std::string part = ":";
  part += std::to_string(pid);
  part += '/';
  return part;
}

// "tcp://127.0.0.1:40225" -> "40225".
inline std::string PortOf(const std::string& endpoint) {
  const std::size_t colon = endpoint.rfind(':');
  return colon == std::string::npos ? "" : endpoint.substr(colon + 1);
}

// The small campaign of the tests (tests/integration/small.toml, shared with the shell tests): 2
// regimes x 2 trials x 2 runs = 8 runs, ~10 s of CPU. Its TOML text.
inline std::string SmallConfig() {
  const std::string text = ReadFile(CHAINLAB_SMALL_CONFIG);
  if (text.empty()) throw std::runtime_error(std::string("cannot read ") + CHAINLAB_SMALL_CONFIG);
  return text;
}

// `chainlab status --db DB --lineage-hash`, or "" (with the reason in *error) if it fails.
inline std::string LineageHash(const std::string& db, std::string* error = nullptr) {
  RunResult r = RunChainlab({"status", "--db", db, "--lineage-hash"}, 30s);
  if (r.code() != 0) {
    if (error) *error = r.Describe();
    return "";
  }
  return Trim(r.out);
}

// Runs `chainlab run --db DB ARGS...` to its end (SIGKILLed after `timeout`) and returns DB's lineage
// hash; a test failure if it does not exit 0, does not print `done_line` (unless empty, e.g. "8 of 8
// runs done"), or gives no hash.
inline std::string RunForLineageHash(const std::string& db, const std::vector<std::string>& args,
                                     const std::string& done_line, milliseconds timeout) {
  std::vector<std::string> all = {"run", "--db", db};
  all.insert(all.end(), args.begin(), args.end());
  RunResult run = RunChainlab(all, timeout);
  EXPECT_EQ(run.code(), 0) << run.Describe();
  if (!done_line.empty()) {
    EXPECT_NE(run.out.find(done_line), std::string::npos) << run.out;
  }
  std::string error;
  const std::string hash = LineageHash(db, &error);
  EXPECT_FALSE(hash.empty()) << error;
  return hash;
}

// ---------------------------------------------------------------------------------------------
// SQLite, read-only

// The first column of the first row of `sql` as an integer; nullopt (with *error) on failure.
inline std::optional<long long> QueryInt(const std::string& db_path, const std::string& sql,
                                         std::string* error = nullptr) {
  sqlite3* db = nullptr;
  std::optional<long long> value;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    if (error) *error = db ? sqlite3_errmsg(db) : "cannot open";
    sqlite3_close(db);
    return value;
  }
  sqlite3_busy_timeout(db, 5000);
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr) == SQLITE_OK) {
    const int rc = sqlite3_step(statement);
    if (rc == SQLITE_ROW) value = sqlite3_column_int64(statement, 0);
    else if (error) *error = rc == SQLITE_DONE ? "no row" : sqlite3_errmsg(db);
  } else if (error) {
    *error = sqlite3_errmsg(db);
  }
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return value;
}

inline std::optional<std::string> QueryText(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  std::optional<std::string> value;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 5000);
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr) == SQLITE_OK &&
        sqlite3_step(statement) == SQLITE_ROW) {
      const unsigned char* text = sqlite3_column_text(statement, 0);
      value = text ? reinterpret_cast<const char*>(text) : "";
    }
    sqlite3_finalize(statement);
  }
  sqlite3_close(db);
  return value;
}

}  // namespace chainlab::itest
