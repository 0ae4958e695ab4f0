// What the tests of store/store.h share (store_test.cc, schema_test.cc): a small campaign, a store
// created on it, raw SQL beside the store, and runs driven through the hill climber with synthetic
// results.
#pragma once

#include "store/store.h"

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

#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"
#include "common/genome.h"
#include "common/rng.h"
#include "common/version.h"
#include "tests/campaign/test_campaign.h"
#include "tests/test_util.h"

namespace chainlab::store_testing {

using testing::Contains;
using testing::SameGenome;
using testing::ScratchDir;

constexpr const char* kFingerprint = "model-fp-1";
constexpr const char* kNumerics = "numerics-fp-1";

// Two regimes x two trials x one run: runs 0 (quadruped, d 0), 1 (quadruped, d 1), 2 (hexapod, d 0),
// 3 (hexapod, d 1).
inline CampaignConfig StoreConfig(double budget = 1e12, int failure_generations = 40, bool record_evaluations = false) {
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

// One regime (quadruped), two trials (d = 0 and 1 m), `runs` runs per trial and variant, and the
// first `variants` (1 to 4) of: "default" (sets nothing), "sensor_back" (model.back_sensor_x = 0.9),
// "eqn3" (model.fitness_form), "slow_ease" (scaffold.ease_steps = 100).
inline CampaignConfig VariantsConfig(int runs, int variants) {
  static constexpr const char* kVariants[] = {
      "[[variants]]\nname = \"default\"\n",
      "[[variants]]\nname = \"sensor_back\"\nmodel.back_sensor_x = 0.9\n",
      "[[variants]]\nname = \"eqn3\"\nmodel.fitness_form = \"eqn3\"\n",
      "[[variants]]\nname = \"slow_ease\"\nscaffold.ease_steps = 100\n",
  };
  std::string toml = "[campaign]\nname = \"variants\"\nseed = 1729\nregimes = [\"quadruped\"]\n"
                     "initial_distances = [0.0, 1.0]\nruns_per_trial = " +
                     std::to_string(runs) + "\n[budget]\nunit = \"steps\"\nper_run = 100000\n";
  for (int v = 0; v < variants && v < 4; ++v) toml += kVariants[v];
  auto config = ParseCampaignConfig(toml, "variants config");
  EXPECT_TRUE(config.ok()) << config.status().message();
  return config.ok() ? config.value() : CampaignConfig{};
}

// Made-up model fingerprints of `config`'s variants: "model-fp-V".
inline std::vector<std::string> MadeUpVariantFingerprints(const CampaignConfig& config) {
  std::vector<std::string> out;
  for (int v = 0; v < config.variant_count(); ++v) out.push_back("model-fp-" + std::to_string(v));
  return out;
}

inline std::vector<RunState> InitialRuns(const CampaignConfig& config) {
  std::vector<RunState> runs;
  for (int id = 0; id < config.total_runs(); ++id) runs.push_back(InitialRunState(config, id));
  return runs;
}

inline std::unique_ptr<Store> OpenStore(const std::string& path) {
  auto store = Store::Open(path);
  EXPECT_TRUE(store.ok()) << store.status().message();
  return store.ok() ? std::move(store).value() : nullptr;
}

inline std::unique_ptr<Store> CreateStore(const std::string& path, const CampaignConfig& config) {
  std::unique_ptr<Store> store = OpenStore(path);
  if (!store) return nullptr;
  Status s =
      store->CreateCampaign(config, {kFingerprint, kNumerics, {}}, "9.9.9", static_cast<int>(kProtocolVersion), InitialRuns(config));
  EXPECT_TRUE(s.ok()) << s.message();
  return store;
}

// A new store at `path` holding `config` (with variants: MadeUpVariantFingerprints).
inline std::unique_ptr<Store> CreateVariantsStore(const std::string& path, const CampaignConfig& config) {
  std::unique_ptr<Store> store = OpenStore(path);
  if (!store) return nullptr;
  Status s = store->CreateCampaign(config, {kFingerprint, kNumerics, MadeUpVariantFingerprints(config)}, "9.9.9",
                                   static_cast<int>(kProtocolVersion), InitialRuns(config));
  EXPECT_TRUE(s.ok()) << s.message();
  return store;
}

// A second connection to the store's file, for the raw SQL of the tests (the store keeps its own
// connection to itself).
inline Database Raw(const Store& store) {
  auto db = Database::Open(store.path(), Database::Mode::kReadWrite);
  EXPECT_TRUE(db.ok()) << db.status().message();
  return db.ok() ? std::move(db).value() : Database();
}

inline std::int64_t Count(Store& store, const std::string& sql) {
  Database raw = Raw(store);
  Statement q = raw.Prepare(sql);
  EXPECT_TRUE(q.ok()) << q.error().message();
  if (!q.ok() || !q.Step()) return -1;
  return q.Int(0);
}

// Turns a current database into the schema-5 database the previous chainlab wrote: schema 6 added
// variants (the table and runs.variant), cut_off_lifts, and three columns of run_state.
inline void DowngradeToSchema5(Store& store) {
  ASSERT_TRUE(Raw(store)
                  .Exec("DROP VIEW run_state; ALTER TABLE runs DROP COLUMN variant; DROP TABLE variants; "
                        "DROP TABLE cut_off_lifts; "
                        "CREATE VIEW run_state AS SELECT run_id, regime, morphology, trial, initial_distance, "
                        "run_index, status, target_distance, target_distance - initial_distance AS progress, "
                        "evaluation_steps, parent_fitness, generation, evaluations, steps_spent, cpu_seconds_spent, "
                        "lineage_length, successes, easings FROM runs; UPDATE schema_version SET version = 5")
                  .ok());
}

inline void ExpectSameRunState(const RunState& a, const RunState& b) {
  EXPECT_EQ(a.run_id, b.run_id);
  EXPECT_EQ(a.morphology, b.morphology);
  EXPECT_EQ(a.regime, b.regime);
  EXPECT_EQ(a.trial, b.trial);
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.initial_distance, b.initial_distance);
  EXPECT_EQ(a.campaign_seed, b.campaign_seed);
  EXPECT_EQ(a.phase, b.phase) << RunPhaseName(a.phase) << " vs " << RunPhaseName(b.phase);
  EXPECT_EQ(a.resume_phase, b.resume_phase);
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

using testing::Outcome;

// Drives run `run` of `config` with the results `outcome` gives (by evaluation ordinal), recording
// every transition in `store` (if given) and committing every `commit_every` transitions and at
// the end; stops when `stop` says so. Returns the genome adopted at each lineage ordinal.
struct Driven {
  RunState state;
  std::vector<Genome> adopted;  // by lineage ordinal
};
inline Driven Drive(const CampaignConfig& config, Store* store, int run,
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
inline EvaluationResult Growing(std::int64_t ordinal, const RunState&) {
  return Outcome(0.001 * static_cast<double>(ordinal + 1));
}

inline bool AtGeneration150(const RunState& s) { return s.generation >= 150; }

// A few children, a success at evaluation 3 and its hardening, a failed re-evaluation (evaluation
// 4, fitness 0.05), then children again; CPU time on every evaluation.
inline EvaluationResult SucceedsAtThree(std::int64_t n, const RunState&) {
  if (n == 3) return Outcome(1.5, true, 100, 0.125);
  return Outcome(n == 4 ? 0.05 : 0.1 * static_cast<double>(n % 4), false, 90, 0.25);
}
inline bool UpToSevenEvaluations(const RunState& s) { return s.evaluations >= 7; }

inline void WriteBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

inline std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace chainlab::store_testing
