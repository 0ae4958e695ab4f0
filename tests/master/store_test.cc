// Tests of master/store.h: the campaign database's schema, the campaign and run-state round trips,
// buffered writes and Commit, the refusal of files that are not this chainlab's database, genome
// blobs, lineage reconstruction from checkpoints, the lineage hash and the performance views.
// Every database lives in a scratch directory of the test, removed afterwards.
#include "master/store.h"

#include <sqlite3.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "common/genome.h"
#include "common/rng.h"
#include "master/campaign_config.h"
#include "master/hill_climber.h"
#include "proto/wire.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::SameGenome;
using testing::ScratchDir;

constexpr const char* kFingerprint = "model-fp-1";

// Two regimes x two trials x one run: runs 0 (quadruped, d 0), 1 (quadruped, d 1), 2 (hexapod, d 0),
// 3 (hexapod, d 1).
CampaignConfig StoreConfig(double budget = 1e12, int failure_generations = 40, bool record_evaluations = false) {
  const std::string toml = R"(
[campaign]
name = "store"
seed = 77
regimes = ["quadruped", "hexapod"]
initial_distances = [0.0, 1.0]
runs_per_trial = 1
[budget]
unit = "steps"
per_run = )" + std::to_string(budget) +
                           R"(
[scaffold]
failure_generations = )" + std::to_string(failure_generations) +
                           R"(
[store]
checkpoint_every = 64
record_evaluations = )" + (record_evaluations ? "true" : "false") +
                           "\n";
  auto config = ParseCampaignConfig(toml, "store config");
  EXPECT_TRUE(config.ok()) << config.status().message();
  return config.ok() ? config.value() : CampaignConfig{};
}

std::vector<RunState> InitialRuns(const CampaignConfig& config) {
  std::vector<RunState> runs;
  for (int id = 0; id < config.total_runs(); ++id) runs.push_back(InitialRunState(config, id));
  return runs;
}

std::unique_ptr<Store> OpenStore(const std::string& path) {
  auto store = Store::Open(path);
  EXPECT_TRUE(store.ok()) << store.status().message();
  return store.ok() ? std::move(store).value() : nullptr;
}

std::unique_ptr<Store> CreateStore(const std::string& path, const CampaignConfig& config) {
  std::unique_ptr<Store> store = OpenStore(path);
  if (!store) return nullptr;
  Status s =
      store->CreateCampaign(config, kFingerprint, "9.9.9", static_cast<int>(kProtocolVersion), InitialRuns(config));
  EXPECT_TRUE(s.ok()) << s.message();
  return store;
}

// A second connection to the store's file, for the raw SQL of the tests (the store keeps its own
// connection to itself).
Database Raw(const Store& store) {
  auto db = Database::Open(store.path(), Database::Mode::kReadWrite);
  EXPECT_TRUE(db.ok()) << db.status().message();
  return db.ok() ? std::move(db).value() : Database();
}

std::int64_t Count(Store& store, const std::string& sql) {
  Database raw = Raw(store);
  Statement q = raw.Prepare(sql);
  EXPECT_TRUE(q.ok()) << q.error().message();
  if (!q.ok() || !q.Step()) return -1;
  return q.Int(0);
}

void ExpectSameRunState(const RunState& a, const RunState& b) {
  EXPECT_EQ(a.run_id, b.run_id);
  EXPECT_EQ(a.morphology, b.morphology);
  EXPECT_EQ(a.regime, b.regime);
  EXPECT_EQ(a.trial, b.trial);
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.initial_distance, b.initial_distance);
  EXPECT_EQ(a.campaign_seed, b.campaign_seed);
  EXPECT_EQ(a.phase, b.phase) << RunPhaseName(a.phase) << " vs " << RunPhaseName(b.phase);
  EXPECT_TRUE(SameGenome(a.parent, b.parent));
  EXPECT_EQ(a.parent_fitness, b.parent_fitness);
  EXPECT_EQ(a.target_distance, b.target_distance);
  EXPECT_EQ(a.evaluation_steps, b.evaluation_steps);
  EXPECT_EQ(a.generation, b.generation);
  EXPECT_EQ(a.generations_since_event, b.generations_since_event);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.steps_spent, b.steps_spent);
  EXPECT_EQ(a.cpu_seconds_spent, b.cpu_seconds_spent);
  EXPECT_EQ(a.lineage_length, b.lineage_length);
  EXPECT_EQ(a.successes, b.successes);
  EXPECT_EQ(a.easings, b.easings);
}

EvaluationResult Outcome(double fitness, bool success = false, int steps = 100, double cpu = 0.0) {
  EvaluationResult r;
  r.fitness = fitness;
  r.success = success;
  r.first_success_step = success ? 10 : -1;
  r.steps_simulated = steps;
  r.cpu_seconds = cpu;
  return r;
}

// Drives run `run` of `config` with the results `outcome` gives (by evaluation ordinal), recording
// every transition in `store` (if given) and committing every `commit_every` transitions and at
// the end; stops when `stop` says so. Returns the genome adopted at each lineage ordinal.
struct Driven {
  RunState state;
  std::vector<Genome> adopted;  // by lineage ordinal
};
Driven Drive(const CampaignConfig& config, Store* store, int run,
             const std::function<EvaluationResult(std::int64_t ordinal, const RunState&)>& outcome,
             const std::function<bool(const RunState&)>& stop, int commit_every = 17) {
  Driven d{InitialRunState(config, run), {}};
  int since_commit = 0;
  while (!stop(d.state)) {
    std::optional<PendingEvaluation> p = NextEvaluation(config, d.state);
    if (!p) break;
    const EvaluationResult r = outcome(p->ordinal, d.state);
    const Transition t = Apply(config, d.state, *p, r);
    if (t.adopted) {
      EXPECT_EQ(t.adopted->ordinal, static_cast<std::int64_t>(d.adopted.size()));
      d.adopted.push_back(p->genome);
    }
    if (store) {
      store->RecordTransition(config, d.state, *p, r, t, "worker-a");
      if (++since_commit == commit_every) {
        Status s = store->Commit();
        EXPECT_TRUE(s.ok()) << s.message();
        since_commit = 0;
      }
    }
  }
  if (store) {
    Status s = store->Commit();
    EXPECT_TRUE(s.ok()) << s.message();
  }
  return d;
}

// Fitness that grows with every evaluation, so that every child is adopted (re-evaluations too
// return more than the parent had).
EvaluationResult Growing(std::int64_t ordinal, const RunState&) {
  return Outcome(0.001 * static_cast<double>(ordinal + 1));
}

bool AtGeneration150(const RunState& s) { return s.generation >= 150; }

// A few children, a success at evaluation 3 and its hardening, a failed re-evaluation (evaluation
// 4, fitness 0.05), then children again; CPU time on every evaluation.
EvaluationResult SucceedsAtThree(std::int64_t n, const RunState&) {
  if (n == 3) return Outcome(1.5, true, 100, 0.125);
  return Outcome(n == 4 ? 0.05 : 0.1 * static_cast<double>(n % 4), false, 90, 0.25);
}
bool UpToSevenEvaluations(const RunState& s) { return s.evaluations >= 7; }

void WriteBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(StoreSchema, NewFileGetsEveryTableAndView) {
  ScratchDir dir;
  const std::string path = dir.File("new.db");
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  std::map<std::string, std::string> objects;  // name -> type
  Database raw = Raw(*store);
  Statement q = raw.Prepare("SELECT name, type FROM sqlite_schema WHERE name NOT LIKE 'sqlite_%'");
  ASSERT_TRUE(q.ok());
  while (q.Step()) objects[q.Text(0)] = q.Text(1);
  for (const char* table : {"campaign", "runs", "lineage", "scaffold_events", "successes", "reevaluations", "workers",
                            "evaluations", "schema_version"}) {
    EXPECT_EQ(objects[table], "table") << table;
  }
  for (const char* view : {"run_state", "run_performance_hourly", "run_performance_by_share"}) {
    EXPECT_EQ(objects[view], "view") << view;
  }
  EXPECT_EQ(Count(*store, "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM schema_version"), 1);
  EXPECT_EQ(Count(*store, "PRAGMA application_id"), kApplicationId);
  EXPECT_FALSE(store->HasCampaign());
  store.reset();
  // And it opens again as a chainlab database.
  EXPECT_TRUE(OpenStore(path));
}

TEST(StoreSchema, EmptyFileGetsTheSchema) {
  ScratchDir dir;
  const std::string path = dir.File("empty.db");
  WriteBytes(path, {});
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'runs'"), 1);
}

TEST(StoreCampaign, CreateAndReadTheCampaign) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = OpenStore(dir.File("c.db"));
  ASSERT_TRUE(store);
  EXPECT_FALSE(store->HasCampaign());
  ASSERT_TRUE(store->CreateCampaign(config, kFingerprint, "9.9.9", 5, InitialRuns(config)).ok());
  EXPECT_TRUE(store->HasCampaign());
  auto record = store->ReadCampaign();
  ASSERT_TRUE(record.ok()) << record.status().message();
  const CampaignRecord& c = record.value();
  EXPECT_EQ(c.name, "store");
  EXPECT_EQ(c.config_toml, FormatCampaignConfig(config));
  EXPECT_EQ(c.model_fingerprint, kFingerprint);
  EXPECT_EQ(c.chainlab_version, "9.9.9");
  EXPECT_EQ(c.protocol_version, 5);
  EXPECT_EQ(c.seed, 77u);
  EXPECT_EQ(c.total_runs, 4);
  EXPECT_TRUE(std::regex_match(c.created_at, std::regex("[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z")))
      << c.created_at;
  // The stored config parses back to the campaign.
  auto stored = ParseCampaignConfig(c.config_toml, "stored");
  ASSERT_TRUE(stored.ok()) << stored.status().message();
  EXPECT_EQ(FormatCampaignConfig(stored.value()), c.config_toml);
}

TEST(StoreCampaign, ReadCampaignOfAnEmptyDatabaseIsNotFound) {
  ScratchDir dir;
  std::unique_ptr<Store> store = OpenStore(dir.File("none.db"));
  ASSERT_TRUE(store);
  auto record = store->ReadCampaign();
  ASSERT_FALSE(record.ok());
  EXPECT_EQ(record.status().code(), Status::Code::kNotFound);
}

TEST(StoreRuns, InitialRunsRoundTrip) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("r.db"), config);
  ASSERT_TRUE(store);
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  const std::vector<RunState> expected = InitialRuns(config);
  ASSERT_EQ(runs.value().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(i);
    ExpectSameRunState(runs.value()[i], expected[i]);
  }
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM runs WHERE parent_genome IS NULL"), 4);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM runs WHERE status = 'initial'"), 4);
}

TEST(StoreRuns, CommittedTransitionsGiveTheStateAfter) {
  ScratchDir dir;
  const std::string path = dir.File("t.db");
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(path, config);
  ASSERT_TRUE(store);
  // Run 1: a few children, a success and its hardening, a failed re-evaluation, with CPU time.
  const Driven driven = Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
  ASSERT_EQ(driven.state.successes, 1);
  ASSERT_GT(driven.state.lineage_length, 1);
  store.reset();
  std::unique_ptr<Store> reopened = OpenStore(path);
  ASSERT_TRUE(reopened);
  auto runs = reopened->LoadRuns(config);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  ASSERT_EQ(runs.value().size(), 4u);
  ExpectSameRunState(runs.value()[1], driven.state);
  ExpectSameRunState(runs.value()[0], InitialRunState(config, 0));
  ExpectSameRunState(runs.value()[3], InitialRunState(config, 3));
  EXPECT_EQ(Count(*reopened, "SELECT count(*) FROM lineage WHERE run_id = 1"), driven.state.lineage_length);
  EXPECT_EQ(Count(*reopened, "SELECT count(*) FROM successes WHERE run_id = 1"), 1);
  EXPECT_EQ(Count(*reopened, "SELECT count(*) FROM scaffold_events WHERE run_id = 1 AND kind = 'harden'"), 1);
  // The success row holds the genome that succeeded, at the distance it succeeded at.
  Database raw = Raw(*reopened);
  Statement q = raw.Prepare("SELECT target_distance, genome, fitness FROM successes WHERE run_id = 1");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Real(0), 1.0);
  EXPECT_EQ(q.Real(2), 1.5);
  auto genome = GenomeFromBlob(q.Blob(1), driven.state.parent.shape());
  ASSERT_TRUE(genome.ok());
  // Evaluation 3 succeeded: the fourth parent adopted (lineage ordinal 3), later replaced.
  ASSERT_GE(driven.adopted.size(), 5u);
  EXPECT_TRUE(SameGenome(genome.value(), driven.adopted[3]));
  EXPECT_FALSE(SameGenome(genome.value(), driven.state.parent));
  // The run_state view follows.
  EXPECT_EQ(Count(*reopened, "SELECT evaluations FROM run_state WHERE run_id = 1"), 7);
  // Evaluation 3 (the success) is the success's and its lineage entry's evaluation ordinal.
  EXPECT_EQ(Count(*reopened, "SELECT evaluation_ordinal FROM successes WHERE run_id = 1"), 3);
  EXPECT_EQ(Count(*reopened, "SELECT evaluation_ordinal FROM lineage WHERE run_id = 1 AND ordinal = 3"), 3);
  EXPECT_EQ(Count(*reopened, "SELECT count(*) FROM lineage WHERE run_id = 1 AND evaluation_ordinal IS NULL"), 0);
}

TEST(StoreRuns, ReevaluationsRecordTheParentsFitnessAfterEachHarden) {
  ScratchDir dir;
  const std::string path = dir.File("r.db");
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(path, config);
  ASSERT_TRUE(store);
  // Evaluation 3 succeeds, so the parent is re-evaluated (evaluation 4) 0.01 m further, and fails
  // there with fitness 0.05; then children again.
  const Driven driven = Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
  ASSERT_EQ(driven.state.successes, 1);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM reevaluations"), 1);
  Database raw = Raw(*store);
  Statement q = raw.Prepare(
      "SELECT run_id, ordinal, target_distance, evaluation_steps, fitness, success, steps_spent FROM reevaluations");
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Int(0), 1);
  EXPECT_EQ(q.Int(1), 4);
  EXPECT_DOUBLE_EQ(q.Real(2), 1.01);
  EXPECT_EQ(q.Int(3), config.scaffold.initial_steps);
  EXPECT_DOUBLE_EQ(q.Real(4), 0.05);
  EXPECT_EQ(q.Int(5), 0);
  EXPECT_EQ(q.Int(6), 90 * 4 + 100);  // evaluations 0-2 and 4 took 90 steps, evaluation 3 100
}

TEST(StoreRuns, RecordRunStateAloneIsCommitted) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig(150);
  std::unique_ptr<Store> store = CreateStore(dir.File("d.db"), config);
  ASSERT_TRUE(store);
  const Driven driven = Drive(config, store.get(), 2, Growing, [](const RunState&) { return false; });
  ASSERT_EQ(driven.state.phase, RunPhase::kDone);  // Drive stops when NextEvaluation says done
  store->RecordRunState(driven.state);
  ASSERT_TRUE(store->Commit().ok());
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok());
  EXPECT_EQ(runs.value()[2].phase, RunPhase::kDone);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_state WHERE status = 'done'"), 1);
}

TEST(StoreRuns, LoadRunsRefusesAConfigWithOtherRuns) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("o.db"), config);
  ASSERT_TRUE(store);
  CampaignConfig fewer = config;
  fewer.initial_distances = {0.0};
  EXPECT_FALSE(store->LoadRuns(fewer).ok());
  CampaignConfig more = config;
  more.runs_per_trial = 2;
  auto loaded = store->LoadRuns(more);
  ASSERT_FALSE(loaded.ok());
  EXPECT_TRUE(Contains(loaded.status().message(), "4 runs"));
}

TEST(StoreRuns, LoadRunsRefusesAnUnknownStatus) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("u.db"), config);
  ASSERT_TRUE(store);
  ASSERT_TRUE(Raw(*store).Exec("UPDATE runs SET status = 'finished' WHERE run_id = 2").ok());
  auto loaded = store->LoadRuns(config);
  ASSERT_FALSE(loaded.ok()) << "an unknown status must not be read as any phase";
  EXPECT_TRUE(Contains(loaded.status().message(), "run 2"));
  EXPECT_TRUE(Contains(loaded.status().message(), "'finished'"));
}

TEST(StoreCommit, BufferedWritesAreInvisibleUntilCommit) {
  ScratchDir dir;
  const std::string path = dir.File("b.db");
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> writer = CreateStore(path, config);
  ASSERT_TRUE(writer);
  std::unique_ptr<Store> reader = OpenStore(path);
  ASSERT_TRUE(reader);

  RunState s = InitialRunState(config, 0);
  for (int i = 0; i < 5; ++i) {
    auto p = NextEvaluation(config, s);
    ASSERT_TRUE(p);
    const EvaluationResult r = Outcome(0.1 * (i + 1));
    const Transition t = Apply(config, s, *p, r);
    writer->RecordTransition(config, s, *p, r, t, "w");
  }
  EXPECT_GT(writer->buffered(), 0u);
  EXPECT_EQ(Count(*reader, "SELECT count(*) FROM lineage"), 0);
  EXPECT_EQ(Count(*reader, "SELECT evaluations FROM runs WHERE run_id = 0"), 0);

  ASSERT_TRUE(writer->Commit().ok());
  EXPECT_EQ(writer->buffered(), 0u);
  EXPECT_EQ(Count(*reader, "SELECT count(*) FROM lineage"), 5);
  EXPECT_EQ(Count(*reader, "SELECT evaluations FROM runs WHERE run_id = 0"), 5);
  // A commit with nothing buffered changes nothing and succeeds.
  EXPECT_TRUE(writer->Commit().ok());
  EXPECT_EQ(Count(*reader, "SELECT count(*) FROM lineage"), 5);
}

TEST(StoreCommit, DroppedStoreLosesOnlyItsUncommittedBuffer) {
  ScratchDir dir;
  const std::string path = dir.File("k.db");
  const CampaignConfig config = StoreConfig();
  RunState committed;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    RunState s = InitialRunState(config, 0);
    for (int i = 0; i < 6; ++i) {
      auto p = NextEvaluation(config, s);
      ASSERT_TRUE(p);
      const EvaluationResult r = Outcome(0.1 * (i + 1));
      const Transition t = Apply(config, s, *p, r);
      store->RecordTransition(config, s, *p, r, t, "w");
      if (i == 2) {
        ASSERT_TRUE(store->Commit().ok());
        committed = s;
      }
    }
  }  // "killed" with three transitions buffered
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok());
  ExpectSameRunState(runs.value()[0], committed);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM lineage"), 3);
}

TEST(StoreCommit, WorkersAndTheirEvaluationCountsAreRecorded) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("w.db"), config);
  ASSERT_TRUE(store);
  store->RecordWorker({"host:1", "host", 1, 2, false, "host:9", "KEY1"});
  WorkerCounts first;
  first.accepted = 5;
  first.rejected[static_cast<std::size_t>(ResultRule::kFirstSuccessStep)] = 2;
  store->RecordWorkerCounts("host:1", first);
  ASSERT_TRUE(store->Commit().ok());
  store->RecordWorker({"host:1", "host", 1, 4, true, "host:9", "KEY1"});  // a repeated hello replaces the record
  WorkerCounts second;
  second.accepted = 3;
  second.rejected[static_cast<std::size_t>(ResultRule::kFirstSuccessStep)] = 1;
  second.rejected[static_cast<std::size_t>(ResultRule::kFitnessRange)] = 4;
  second.verified = 6;
  second.disagreements = 1;
  store->RecordWorkerCounts("host:1", second);
  store->RecordCutOff("host:1", "3 invalid results in a row");
  ASSERT_TRUE(store->Commit().ok());
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM workers"), 1);
  EXPECT_EQ(Count(*store, "SELECT evaluations FROM workers WHERE worker_id = 'host:1'"), 8);
  EXPECT_EQ(Count(*store, "SELECT capacity FROM workers WHERE worker_id = 'host:1'"), 4);
  EXPECT_EQ(Count(*store, "SELECT results_rejected FROM workers WHERE worker_id = 'host:1'"), 7);
  EXPECT_EQ(Count(*store, "SELECT results_verified FROM workers WHERE worker_id = 'host:1'"), 6);
  EXPECT_EQ(Count(*store, "SELECT count FROM worker_rejections WHERE rule = 'first_success_step'"), 3);
  EXPECT_EQ(Count(*store, "SELECT count FROM worker_rejections WHERE rule = 'fitness_range'"), 4);
  auto workers = store->Workers();
  ASSERT_TRUE(workers.ok());
  ASSERT_EQ(workers.value().cut_off.size(), 1u);
  EXPECT_EQ(workers.value().cut_off[0].public_key, "KEY1");
  EXPECT_EQ(workers.value().cut_off[0].reason, "3 invalid results in a row");
  EXPECT_EQ(workers.value().disagreements, 1);
}

TEST(StoreCommit, EvaluationsAreRecordedOnlyWhenConfigured) {
  ScratchDir dir;
  for (bool record : {false, true}) {
    SCOPED_TRACE(record);
    const CampaignConfig config = StoreConfig(1e12, 40, record);
    std::unique_ptr<Store> store = CreateStore(dir.File(record ? "e1.db" : "e0.db"), config);
    ASSERT_TRUE(store);
    Drive(config, store.get(), 0, Growing, [](const RunState& s) { return s.evaluations >= 9; });
    EXPECT_EQ(Count(*store, "SELECT count(*) FROM evaluations"), record ? 9 : 0);
    if (record) {
      EXPECT_EQ(Count(*store, "SELECT count(*) FROM evaluations WHERE worker_id = 'worker-a'"), 9);
    }
  }
}

TEST(StoreRefusal, FileOfRandomBytesIsNotAnSqliteDatabase) {
  ScratchDir dir;
  const std::string path = dir.File("random.bin");
  Rng rng(5);
  std::vector<std::uint8_t> bytes(8192);
  for (auto& b : bytes) b = static_cast<std::uint8_t>(rng.Next());
  WriteBytes(path, bytes);
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "not an SQLite database"));
  EXPECT_EQ(ReadBytes(path), bytes);  // left as it was
}

TEST(StoreRefusal, SqliteDatabaseOfAnotherApplication) {
  ScratchDir dir;
  const std::string path = dir.File("other.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE foo (x INTEGER); INSERT INTO foo VALUES (1);", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);

  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "another application"));

  // Untouched: still only its own table.
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT count(*) FROM sqlite_schema", -1, &q, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(q, 0), 1);
  sqlite3_finalize(q);
  sqlite3_close(db);
}

TEST(StoreRefusal, DatabaseOfANewerSchema) {
  ScratchDir dir;
  const std::string path = dir.File("newer.db");
  {
    std::unique_ptr<Store> store = CreateStore(path, StoreConfig());
    ASSERT_TRUE(store);
    ASSERT_TRUE(Raw(*store).Exec("UPDATE schema_version SET version = " + std::to_string(kSchemaVersion + 1)).ok());
  }
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "newer"));
  EXPECT_TRUE(Contains(store.status().message(), std::to_string(kSchemaVersion + 1)));
}

// Turns a current database into the schema-2 database the previous chainlab wrote (schema 3 only
// added the speculation columns of runs, the checks' columns of workers, and three tables).
void DowngradeToSchema2(Store& store) {
  std::string sql;
  for (const char* column :
       {"speculative_dispatched", "speculative_applied", "speculative_wasted", "wasted_steps", "wasted_cpu_seconds"}) {
    sql += std::string("ALTER TABLE runs DROP COLUMN ") + column + "; ";
  }
  for (const char* column : {"worker_group", "public_key", "status", "cut_off_reason", "cut_off_at", "results_rejected",
                             "results_verified", "disagreements"}) {
    sql += std::string("ALTER TABLE workers DROP COLUMN ") + column + "; ";
  }
  sql +=
      "DROP TABLE worker_rejections; DROP TABLE disagreements; DROP TABLE master_progress; "
      "UPDATE schema_version SET version = 2";
  ASSERT_TRUE(Raw(store).Exec(sql).ok());
}

// And into the schema-1 database before that (schema 2 only added the reevaluations table and the
// two evaluation_ordinal columns).
void DowngradeToSchema1(Store& store) {
  DowngradeToSchema2(store);
  ASSERT_TRUE(Raw(store)
                  .Exec("DROP TABLE reevaluations; ALTER TABLE lineage DROP COLUMN evaluation_ordinal; "
                        "ALTER TABLE successes DROP COLUMN evaluation_ordinal; "
                        "UPDATE schema_version SET version = 1")
                  .ok());
}

TEST(StoreMigration, SchemaTwoDatabaseIsMigratedAndKeepsItsRows) {
  ScratchDir dir;
  const std::string path = dir.File("v2.db");
  const CampaignConfig config = StoreConfig();
  Driven driven;
  std::string hash_before;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    driven = Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    hash_before = store->LineageHash().value();
    DowngradeToSchema2(*store);
  }
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM master_progress"), 0);
  EXPECT_EQ(Count(*store, "SELECT total(speculative_dispatched) FROM runs"), 0);
  EXPECT_EQ(store->LineageHash().value(), hash_before);
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  ExpectSameRunState(runs.value()[1], driven.state);
  std::unique_ptr<Store> fresh = OpenStore(dir.File("fresh.db"));
  ASSERT_TRUE(fresh);
  for (const char* table : {"runs", "workers", "worker_rejections", "disagreements", "master_progress"}) {
    Database a = Raw(*store), b = Raw(*fresh);
    Statement qa = a.Prepare(std::string("SELECT group_concat(name) FROM pragma_table_info('") + table + "')");
    Statement qb = b.Prepare(std::string("SELECT group_concat(name) FROM pragma_table_info('") + table + "')");
    ASSERT_TRUE(qa.Step() && qb.Step());
    EXPECT_EQ(qa.Text(0), qb.Text(0)) << table;
  }
}

TEST(StoreMigration, SchemaOneDatabaseIsMigratedAndKeepsItsRows) {
  ScratchDir dir;
  const std::string path = dir.File("v1.db");
  const CampaignConfig config = StoreConfig();
  Driven driven;
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    driven = Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    DowngradeToSchema1(*store);
  }
  std::unique_ptr<Store> store = OpenStore(path);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT version FROM schema_version"), kSchemaVersion);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM reevaluations"), 0);  // the history before is not known
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM lineage WHERE evaluation_ordinal IS NULL"),
            driven.state.lineage_length);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM successes WHERE evaluation_ordinal IS NULL"), 1);
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  ExpectSameRunState(runs.value()[1], driven.state);
  // The migrated file has the columns a new file has, in the same order.
  auto columns = [](Store& s, const std::string& table) {
    std::string names;
    Database raw = Raw(s);
    Statement q = raw.Prepare("SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid");
    while (q.Step()) names += q.Text(0) + ",";
    return names;
  };
  std::unique_ptr<Store> fresh = OpenStore(dir.File("fresh.db"));
  ASSERT_TRUE(fresh);
  for (const char* table : {"lineage", "successes", "reevaluations"}) {
    EXPECT_EQ(columns(*store, table), columns(*fresh, table)) << table;
  }
  // And the campaign goes on: new rows get their evaluation ordinals.
  Drive(config, store.get(), 0, SucceedsAtThree, UpToSevenEvaluations);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM reevaluations WHERE run_id = 0"), 1);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM lineage WHERE run_id = 0 AND evaluation_ordinal IS NULL"), 0);
}

TEST(StoreMigration, ReadOnlyOpenReadsSchemaOneWithoutMigrating) {
  ScratchDir dir;
  const std::string path = dir.File("v1.db");
  const CampaignConfig config = StoreConfig();
  {
    std::unique_ptr<Store> store = CreateStore(path, config);
    ASSERT_TRUE(store);
    Drive(config, store.get(), 1, SucceedsAtThree, UpToSevenEvaluations);
    DowngradeToSchema1(*store);
  }
  const std::vector<std::uint8_t> before = ReadBytes(path);
  {
    auto store = Store::Open(path, Store::Access::kReadOnly);
    ASSERT_TRUE(store.ok()) << store.status().message();
    EXPECT_EQ(store.value()->schema_version(), 1);
    auto hash = store.value()->LineageHash();
    ASSERT_TRUE(hash.ok()) << hash.status().message();
    auto runs = store.value()->LoadRuns(config);
    ASSERT_TRUE(runs.ok()) << runs.status().message();
    EXPECT_EQ(runs.value()[1].successes, 1);
  }
  EXPECT_EQ(ReadBytes(path), before);  // not a byte written
}

TEST(StoreRefusal, ReadOnlyOpenCreatesNothing) {
  ScratchDir dir;
  const std::string missing = dir.File("missing.db");
  EXPECT_FALSE(Store::Open(missing, Store::Access::kReadOnly).ok());
  EXPECT_FALSE(std::filesystem::exists(missing));
  const std::string empty = dir.File("empty.db");
  WriteBytes(empty, {});
  auto store = Store::Open(empty, Store::Access::kReadOnly);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), "holds no campaign"));
  EXPECT_EQ(std::filesystem::file_size(empty), 0u);
}

TEST(StoreMigration, FailedMigrationLeavesTheFileUnchanged) {
  ScratchDir dir;
  const std::string path = dir.File("v1.db");
  {
    std::unique_ptr<Store> store = CreateStore(path, StoreConfig());
    ASSERT_TRUE(store);
    DowngradeToSchema1(*store);
    // A table in the way of the migration's CREATE TABLE.
    ASSERT_TRUE(Raw(*store).Exec("CREATE TABLE reevaluations (x INTEGER)").ok());
  }
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "schema version 1"));
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* q = nullptr;
    ASSERT_EQ(
        sqlite3_prepare_v2(db,
                           "SELECT (SELECT version FROM schema_version), "
                           "(SELECT count(*) FROM pragma_table_info('lineage') WHERE name = 'evaluation_ordinal')",
                           -1, &q, nullptr),
        SQLITE_OK);
    ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
    EXPECT_EQ(sqlite3_column_int(q, 0), 1);
    EXPECT_EQ(sqlite3_column_int(q, 1), 0);  // the ALTER TABLE before the failure was rolled back
    sqlite3_finalize(q);
    sqlite3_close(db);
  }
}

TEST(StoreRefusal, SchemaVersionZeroIsRefused) {
  ScratchDir dir;
  const std::string path = dir.File("zero.db");
  {
    std::unique_ptr<Store> store = CreateStore(path, StoreConfig());
    ASSERT_TRUE(store);
    ASSERT_TRUE(Raw(*store).Exec("UPDATE schema_version SET version = 0").ok());
  }
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
  EXPECT_TRUE(Contains(store.status().message(), "schema version 0"));
}

TEST(StoreRefusal, MissingDirectoryIsAnErrorNamingThePath) {
  const std::string path = "/nonexistent-chainlab-dir/x.db";
  auto store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_TRUE(Contains(store.status().message(), path));
}

TEST(StoreGenomeBlob, RoundTripIsBitIdentical) {
  const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
  Rng rng(3);
  Genome genome = RandomGenome(shape, PaperRanges(), rng);
  genome.genes()[0] = -0.0;
  genome.genes()[1] = std::numeric_limits<double>::denorm_min();
  genome.genes()[2] = 0.1 + 0.2;
  genome.genes()[3] = -1.7976931348623157e308;
  const std::vector<std::uint8_t> blob = GenomeToBlob(genome);
  ASSERT_EQ(blob.size(), 345u * 8u);
  // Little-endian IEEE doubles: gene 2's first byte is its least significant one.
  std::uint64_t bits;
  std::memcpy(&bits, &genome.genes()[2], 8);
  EXPECT_EQ(blob[16], static_cast<std::uint8_t>(bits & 0xff));
  EXPECT_EQ(blob[23], static_cast<std::uint8_t>(bits >> 56));
  auto back = GenomeFromBlob(blob, shape);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(std::memcmp(back.value().genes().data(), genome.genes().data(), blob.size()), 0);
  EXPECT_TRUE(std::signbit(back.value().genes()[0]));
  EXPECT_EQ(back.value().shape().neurons, shape.neurons);
}

TEST(StoreGenomeBlob, WrongSizeIsRefused) {
  const GenomeShape quadruped = GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard);
  const GenomeShape hexapod = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
  const std::vector<std::uint8_t> blob = GenomeToBlob(Genome(quadruped));
  auto wrong = GenomeFromBlob(blob, hexapod);
  ASSERT_FALSE(wrong.ok());
  EXPECT_TRUE(Contains(wrong.status().message(), std::to_string(209 * 8)));
  EXPECT_TRUE(Contains(wrong.status().message(), std::to_string(345 * 8)));
  std::vector<std::uint8_t> short_blob(blob.begin(), blob.end() - 1);
  EXPECT_FALSE(GenomeFromBlob(short_blob, quadruped).ok());
  EXPECT_FALSE(GenomeFromBlob({}, quadruped).ok());
}

TEST(StoreLineage, EveryAdoptedGenomeIsRebuiltFromCheckpoints) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  ASSERT_EQ(config.checkpoint_every, 64);
  std::unique_ptr<Store> store = CreateStore(dir.File("l.db"), config);
  ASSERT_TRUE(store);
  const Driven d = Drive(config, store.get(), 0, Growing, AtGeneration150);
  ASSERT_EQ(d.state.generation, 150);
  ASSERT_EQ(d.adopted.size(), 151u);  // every child adopted: ordinal k is generation k
  ASSERT_GE(d.state.easings, 3);      // re-evaluations interleaved (failure every 40 generations)
  // Full genomes only at the checkpoints.
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM lineage WHERE run_id = 0 AND genome IS NOT NULL"), 3);
  EXPECT_EQ(Count(*store, "SELECT sum(ordinal) FROM lineage WHERE run_id = 0 AND genome IS NOT NULL"), 0 + 64 + 128);
  for (std::int64_t k : {0, 1, 2, 63, 64, 65, 127, 128, 129, 150}) {
    SCOPED_TRACE(k);
    auto genome = store->LineageGenome(config, 0, k);
    ASSERT_TRUE(genome.ok()) << genome.status().message();
    EXPECT_TRUE(SameGenome(genome.value(), d.adopted[k]));
  }
  auto beyond = store->LineageGenome(config, 0, 151);
  ASSERT_FALSE(beyond.ok());
  EXPECT_EQ(beyond.status().code(), Status::Code::kNotFound);
  EXPECT_FALSE(store->LineageGenome(config, 1, 0).ok());  // run 1 never ran
}

TEST(StoreLineage, RebuiltAcrossRejectedChildren) {
  // Half the children are worse than their parent: lineage ordinal and generation part ways, and
  // the rebuild must replay the generations' own mutations.
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("h.db"), config);
  ASSERT_TRUE(store);
  auto outcome = [](std::int64_t n, const RunState& s) {
    const bool worse = s.phase == RunPhase::kChild && (n * 7) % 3 != 0;
    return Outcome(worse ? 0.0 : 0.001 * static_cast<double>(n + 1));
  };
  const Driven d = Drive(config, store.get(), 2, outcome, [](const RunState& s) { return s.generation >= 300; });
  ASSERT_GT(d.adopted.size(), 70u);
  ASSERT_LT(d.adopted.size(), 250u);
  for (std::size_t k = 0; k < d.adopted.size(); ++k) {
    auto genome = store->LineageGenome(config, 2, static_cast<std::int64_t>(k));
    ASSERT_TRUE(genome.ok()) << k << ": " << genome.status().message();
    ASSERT_TRUE(SameGenome(genome.value(), d.adopted[k])) << "ordinal " << k;
  }
  auto runs = store->LoadRuns(config);
  ASSERT_TRUE(runs.ok());
  EXPECT_TRUE(SameGenome(runs.value()[2].parent, d.adopted.back()));
}

// Runs 0 and 3 through a few hundred evaluations with successes, easings and rejected children.
std::string HashAfter(const std::string& path, double cpu, std::int64_t perturbed_ordinal = -1) {
  const CampaignConfig config = StoreConfig(1e12, 20);
  std::unique_ptr<Store> store = CreateStore(path, config);
  if (!store) return "";
  auto outcome = [&](std::int64_t n, const RunState&) {
    double fitness = 0.3 + 0.5 * static_cast<double>((n * 7919) % 101) / 101.0;
    if (n == perturbed_ordinal) fitness += 1e-9;
    return Outcome(n % 37 == 5 ? 1.2 + fitness / 2 : fitness, n % 37 == 5, 100, cpu * static_cast<double>(n + 1));
  };
  for (int run : {0, 3})
    Drive(config, store.get(), run, outcome, [](const RunState& s) { return s.evaluations >= 300; });
  auto hash = store->LineageHash();
  EXPECT_TRUE(hash.ok());
  EXPECT_GT(Count(*store, "SELECT count(*) FROM successes"), 0);
  EXPECT_GT(Count(*store, "SELECT count(*) FROM scaffold_events WHERE kind = 'ease'"), 0);
  return hash.ok() ? hash.value() : "";
}

TEST(StoreLineageHash, EqualForEqualDecisionsWhateverTheCpuTime) {
  ScratchDir dir;
  const std::string a = HashAfter(dir.File("a.db"), 0.01);
  const std::string b = HashAfter(dir.File("b.db"), 0.01);
  const std::string other_cpu = HashAfter(dir.File("c.db"), 0.02);
  ASSERT_EQ(a.size(), 16u);
  EXPECT_TRUE(std::regex_match(a, std::regex("[0-9a-f]{16}")));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, other_cpu);
}

TEST(StoreLineageHash, DiffersWhenOneFitnessDiffers) {
  ScratchDir dir;
  const std::string a = HashAfter(dir.File("a.db"), 0.01);
  // The initial evaluation's fitness (lineage entry 0), a tiny change that alters no decision.
  const std::string b = HashAfter(dir.File("b.db"), 0.01, 0);
  EXPECT_NE(a, b);
  std::unique_ptr<Store> empty = CreateStore(dir.File("e.db"), StoreConfig());
  ASSERT_TRUE(empty);
  auto empty_hash = empty->LineageHash();
  ASSERT_TRUE(empty_hash.ok());
  EXPECT_NE(empty_hash.value(), a);
}

TEST(StoreViews, PerformanceByShareHasNineteenRowsPerRun) {
  ScratchDir dir;
  // Budget 1800 steps: share s covers the first 100 * s steps.
  const CampaignConfig config = StoreConfig(1800);
  std::unique_ptr<Store> store = CreateStore(dir.File("v.db"), config);
  ASSERT_TRUE(store);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_by_share"), 19 * 4);
  for (int run = 0; run < 4; ++run) {
    EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_by_share WHERE run_id = " + std::to_string(run)), 19);
  }
  EXPECT_EQ(Count(*store, "SELECT min(share) FROM run_performance_by_share"), 0);
  EXPECT_EQ(Count(*store, "SELECT max(share) FROM run_performance_by_share"), 18);

  // Run 1 (d0 = 1): the initial parent succeeds (harden at 100 steps), so does its first
  // re-evaluation (200 steps), then the second fails.
  auto outcome = [](std::int64_t n, const RunState&) { return n < 2 ? Outcome(1.5, true) : Outcome(0.5); };
  Drive(config, store.get(), 1, outcome, [](const RunState& s) { return s.evaluations >= 3; });
  Database raw = Raw(*store);
  Statement q =
      raw.Prepare("SELECT share, target_distance FROM run_performance_by_share WHERE run_id = 1 ORDER BY share");
  std::vector<double> distances;
  while (q.Step()) distances.push_back(q.Real(1));
  ASSERT_EQ(distances.size(), 19u);
  EXPECT_EQ(distances[0], 1.0);
  EXPECT_NEAR(distances[1], 1.01, 1e-12);
  EXPECT_NEAR(distances[2], 1.02, 1e-12);
  EXPECT_NEAR(distances[18], 1.02, 1e-12);
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_by_share WHERE run_id = 0 AND target_distance = 0"),
            19);
}

TEST(StoreViews, PerformanceHourlyHasOneRowPerCpuHourStarted) {
  ScratchDir dir;
  const CampaignConfig config = StoreConfig();
  std::unique_ptr<Store> store = CreateStore(dir.File("hr.db"), config);
  ASSERT_TRUE(store);
  auto outcome = [](std::int64_t, const RunState&) { return Outcome(0.1, false, 100, 2000.0); };
  Drive(config, store.get(), 0, outcome, [](const RunState& s) { return s.evaluations >= 4; });  // 8000 s
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_hourly WHERE run_id = 0"), 3);   // hours 0, 1, 2
  EXPECT_EQ(Count(*store, "SELECT count(*) FROM run_performance_hourly WHERE run_id = 1"), 1);
}

}  // namespace
}  // namespace chainlab
