// FindReplayTarget: which recorded controller `chainlab replay` re-evaluates, with which
// environment and ODE seed (the end-to-end replay against real evaluations is in
// tests/analysis/test_report.py).
#include "store/replay.h"

#include <gtest/gtest.h>

#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"
#include "common/rng.h"
#include "common/version.h"
#include "store/store.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::SameGenome;
using testing::ScratchDir;

CampaignConfig ReplayConfig() {
  auto config = ParseCampaignConfig(R"(
[campaign]
name = "replay"
seed = 31
regimes = ["quadruped"]
initial_distances = [0.0, 0.5]
runs_per_trial = 1
[budget]
unit = "steps"
per_run = 1e9
)",
                                    "replay config");
  EXPECT_TRUE(config.ok()) << config.status().message();
  return config.value();
}

struct Recorded {
  std::unique_ptr<Store> store;
  RunState state;
  std::vector<Genome> adopted;           // by lineage ordinal
  std::vector<std::int64_t> adopted_at;  // evaluation ordinal of each adoption
  std::vector<Genome> succeeded;         // by success seq
};

// Run 0 for 12 evaluations: fitness grows, so every child is adopted; evaluations 4 and 8 succeed.
Recorded Record(const std::string& path, const CampaignConfig& config) {
  Recorded r;
  auto store = Store::Open(path);
  EXPECT_TRUE(store.ok()) << store.status().message();
  r.store = std::move(store).value();
  std::vector<RunState> runs;
  for (int id = 0; id < config.total_runs(); ++id) runs.push_back(InitialRunState(config, id));
  EXPECT_TRUE(r.store->CreateCampaign(config, {"fp", "numerics"}, "test", static_cast<int>(kProtocolVersion), runs).ok());
  r.state = runs[0];
  while (r.state.evaluations < 12) {
    auto pending = NextEvaluation(config, r.state);
    EvaluationResult result;
    result.fitness = 0.1 * static_cast<double>(pending->ordinal + 1);
    result.success = pending->ordinal == 4 || pending->ordinal == 8;
    result.steps_simulated = 100;
    const Transition t = Apply(config, r.state, *pending, result);
    if (t.adopted) {
      r.adopted.push_back(pending->genome);
      r.adopted_at.push_back(pending->ordinal);
    }
    if (t.success) r.succeeded.push_back(pending->genome);
    r.store->RecordTransition(config, r.state, *pending, result, t, "w");
  }
  EXPECT_TRUE(r.store->Commit().ok());
  return r;
}

std::uint64_t SeedOf(const CampaignConfig& config, std::int64_t ordinal) {
  return DeriveSeed(config.seed, 0, static_cast<std::uint64_t>(ordinal), SeedPurpose::kEvaluation);
}

TEST(FindReplayTarget, DefaultIsTheCurrentParentWithItsSeedAndEnvironment) {
  ScratchDir dir;
  const CampaignConfig config = ReplayConfig();
  Recorded r = Record(dir.File("c.db"), config);
  auto target = FindReplayTarget(*r.store, config, ReplaySelection{0, std::nullopt, std::nullopt});
  ASSERT_TRUE(target.ok()) << target.status().message();
  EXPECT_TRUE(SameGenome(target.value().input.genome, r.state.parent));
  EXPECT_TRUE(SameGenome(target.value().input.genome, r.adopted.back()));
  EXPECT_EQ(target.value().input.seed, SeedOf(config, r.adopted_at.back()));
  EXPECT_TRUE(target.value().exact_seed);
  EXPECT_DOUBLE_EQ(target.value().recorded_fitness, 0.1 * static_cast<double>(r.adopted_at.back() + 1));
  EXPECT_EQ(target.value().input.morphology, Morphology::kQuadruped);
  EXPECT_TRUE(Contains(target.value().description, "lineage entry " + std::to_string(r.adopted.size() - 1)));
}

TEST(FindReplayTarget, GenerationSelectsTheParentAdoptedAtOrBeforeIt) {
  ScratchDir dir;
  const CampaignConfig config = ReplayConfig();
  Recorded r = Record(dir.File("c.db"), config);
  // Generation 0: the initial random parent, evaluated at d = 0 for the first evaluation's steps.
  auto initial = FindReplayTarget(*r.store, config, ReplaySelection{0, 0, std::nullopt});
  ASSERT_TRUE(initial.ok()) << initial.status().message();
  EXPECT_TRUE(SameGenome(initial.value().input.genome, r.adopted[0]));
  EXPECT_EQ(initial.value().input.seed, SeedOf(config, 0));
  EXPECT_EQ(initial.value().input.target_distance, 0.0);
  EXPECT_EQ(initial.value().input.steps, config.scaffold.initial_steps);
  // Generation 2: whatever was adopted last by then.
  auto raw = Database::Open(r.store->path(), Database::Mode::kReadOnly);
  ASSERT_TRUE(raw.ok());
  Statement q = raw.value().Prepare("SELECT max(ordinal) FROM lineage WHERE run_id = 0 AND generation <= 2");
  ASSERT_TRUE(q.Step());
  const std::int64_t ordinal = q.Int(0);
  auto at2 = FindReplayTarget(*r.store, config, ReplaySelection{0, 2, std::nullopt});
  ASSERT_TRUE(at2.ok()) << at2.status().message();
  EXPECT_TRUE(SameGenome(at2.value().input.genome, r.adopted[static_cast<std::size_t>(ordinal)]));
  EXPECT_EQ(at2.value().input.seed, SeedOf(config, r.adopted_at[static_cast<std::size_t>(ordinal)]));
}

TEST(FindReplayTarget, SuccessSelectsItsGenomeAndDistance) {
  ScratchDir dir;
  const CampaignConfig config = ReplayConfig();
  Recorded r = Record(dir.File("c.db"), config);
  ASSERT_EQ(r.succeeded.size(), 2u);
  auto first = FindReplayTarget(*r.store, config, ReplaySelection{0, std::nullopt, 0});
  ASSERT_TRUE(first.ok()) << first.status().message();
  EXPECT_TRUE(SameGenome(first.value().input.genome, r.succeeded[0]));
  EXPECT_EQ(first.value().input.target_distance, 0.0);
  EXPECT_EQ(first.value().input.seed, SeedOf(config, 4));
  EXPECT_DOUBLE_EQ(first.value().recorded_fitness, 0.5);
  auto last = FindReplayTarget(*r.store, config, ReplaySelection{0, std::nullopt, -1});
  ASSERT_TRUE(last.ok()) << last.status().message();
  EXPECT_TRUE(SameGenome(last.value().input.genome, r.succeeded[1]));
  EXPECT_DOUBLE_EQ(last.value().input.target_distance, 0.01);  // one harden after the first success
  EXPECT_EQ(last.value().input.seed, SeedOf(config, 8));
}

TEST(FindReplayTarget, RowsFromSchemaOneUseEvaluationZerosSeedAndSaySo) {
  ScratchDir dir;
  const CampaignConfig config = ReplayConfig();
  Recorded r = Record(dir.File("c.db"), config);
  auto raw = Database::Open(r.store->path(), Database::Mode::kReadWrite);
  ASSERT_TRUE(raw.ok());
  ASSERT_TRUE(raw.value().Exec("UPDATE successes SET evaluation_ordinal = NULL").ok());
  auto target = FindReplayTarget(*r.store, config, ReplaySelection{0, std::nullopt, 0});
  ASSERT_TRUE(target.ok()) << target.status().message();
  EXPECT_FALSE(target.value().exact_seed);
  EXPECT_EQ(target.value().input.seed, SeedOf(config, 0));
}

TEST(FindReplayTarget, ErrorsNameWhatIsMissing) {
  ScratchDir dir;
  const CampaignConfig config = ReplayConfig();
  Recorded r = Record(dir.File("c.db"), config);
  auto no_run = FindReplayTarget(*r.store, config, ReplaySelection{2, std::nullopt, std::nullopt});
  ASSERT_FALSE(no_run.ok());
  EXPECT_TRUE(Contains(no_run.status().message(), "no run 2"));
  auto unevaluated = FindReplayTarget(*r.store, config, ReplaySelection{1, std::nullopt, std::nullopt});
  ASSERT_FALSE(unevaluated.ok());
  EXPECT_TRUE(Contains(unevaluated.status().message(), "run 1 has no parent yet"));
  auto no_success = FindReplayTarget(*r.store, config, ReplaySelection{0, std::nullopt, 7});
  ASSERT_FALSE(no_success.ok());
  EXPECT_TRUE(Contains(no_success.status().message(), "no success 7"));
  auto none_yet = FindReplayTarget(*r.store, config, ReplaySelection{1, std::nullopt, -1});
  ASSERT_FALSE(none_yet.ok());
  EXPECT_TRUE(Contains(none_yet.status().message(), "no success yet"));
  auto both = FindReplayTarget(*r.store, config, ReplaySelection{0, 3, 0});
  ASSERT_FALSE(both.ok());
  EXPECT_TRUE(Contains(both.status().message(), "not both"));
}

}  // namespace
}  // namespace chainlab
