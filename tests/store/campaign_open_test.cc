// Tests of store/campaign.h: creating a campaign database from a config, resuming it, and the
// checks that keep a database from being resumed with another campaign's config or another robot
// model.
#include "store/campaign.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "campaign/campaign_config.h"
#include "common/version.h"
#include "tests/test_util.h"

namespace chainlab {
namespace {

using testing::Contains;
using testing::SameGenome;
using testing::ScratchDir;

const CampaignFingerprints kModel{"model-aaaa", "numerics-aaaa"};

std::string WriteFile(const ScratchDir& dir, const std::string& name, std::string_view text) {
  const std::string path = dir.File(name);
  std::ofstream(path) << text;
  return path;
}

TEST(OpenOrCreateCampaign, NewDatabaseWithoutConfigAsksForOne) {
  ScratchDir dir;
  const std::string db = dir.File("c.db");
  auto open = OpenOrCreateCampaign(db, std::nullopt, kModel);
  ASSERT_FALSE(open.ok());
  EXPECT_TRUE(Contains(open.status().message(), "--config"));
  EXPECT_TRUE(Contains(open.status().message(), db));
}

TEST(OpenOrCreateCampaign, CreatesAPresetCampaign) {
  ScratchDir dir;
  const std::string db = dir.File("c.db");
  auto open = OpenOrCreateCampaign(db, std::string("trials"), kModel);
  ASSERT_TRUE(open.ok()) << open.status().message();
  const OpenCampaign& c = open.value();
  EXPECT_FALSE(c.resumed);
  EXPECT_EQ(c.config.name, "trials");
  ASSERT_EQ(c.runs.size(), 28u);
  for (int id = 0; id < 28; ++id) {
    EXPECT_EQ(c.runs[id].run_id, id);
    EXPECT_EQ(c.runs[id].phase, RunPhase::kInitial);
  }
  ASSERT_TRUE(c.store);
  auto record = c.store->ReadCampaign();
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(record.value().model_fingerprint, kModel.model);
  EXPECT_EQ(record.value().numerics_fingerprint, kModel.numerics);
  EXPECT_EQ(record.value().protocol_version, static_cast<int>(kProtocolVersion));
  EXPECT_EQ(record.value().total_runs, 28);
  EXPECT_EQ(record.value().config_toml, FormatCampaignConfig(c.config));
}

TEST(OpenOrCreateCampaign, ReopeningWithoutConfigResumesTheSameRuns) {
  ScratchDir dir;
  const std::string db = dir.File("c.db");
  std::vector<RunState> created;
  std::string config_text;
  {
    auto open = OpenOrCreateCampaign(db, std::string("trials"), kModel);
    ASSERT_TRUE(open.ok()) << open.status().message();
    OpenCampaign& c = open.value();
    // Move run 5 on a little, so that "the same runs" means the committed state, not the initial one.
    RunState& run = c.runs[5];
    auto p = NextEvaluation(c.config, run);
    ASSERT_TRUE(p);
    EvaluationResult r;
    r.fitness = 0.25;
    r.steps_simulated = 100;
    const Transition t = Apply(c.config, run, *p, r);
    c.store->RecordTransition(c.config, run, *p, r, t, "w");
    ASSERT_TRUE(c.store->Commit().ok());
    created = c.runs;
    config_text = FormatCampaignConfig(c.config);
  }
  for (const std::optional<std::string>& config :
       {std::optional<std::string>(), std::optional<std::string>("trials")}) {
    SCOPED_TRACE(config.value_or("(no config)"));
    auto resumed = OpenOrCreateCampaign(db, config, kModel);
    ASSERT_TRUE(resumed.ok()) << resumed.status().message();
    const OpenCampaign& c = resumed.value();
    EXPECT_TRUE(c.resumed);
    EXPECT_EQ(FormatCampaignConfig(c.config), config_text);
    ASSERT_EQ(c.runs.size(), created.size());
    for (std::size_t i = 0; i < created.size(); ++i) {
      EXPECT_EQ(c.runs[i].phase, created[i].phase) << i;
      EXPECT_EQ(c.runs[i].evaluations, created[i].evaluations) << i;
      EXPECT_EQ(c.runs[i].parent_fitness, created[i].parent_fitness) << i;
      EXPECT_TRUE(SameGenome(c.runs[i].parent, created[i].parent)) << i;
    }
    EXPECT_EQ(c.runs[5].phase, RunPhase::kChild);
    EXPECT_EQ(c.runs[5].evaluations, 1);
  }
}

TEST(OpenOrCreateCampaign, ConfigFileWithTheSameCampaignResumes) {
  ScratchDir dir;
  const std::string db = dir.File("c.db");
  ASSERT_TRUE(OpenOrCreateCampaign(db, std::string("trials"), kModel).ok());
  const std::string same = WriteFile(dir, "same.toml", PresetText("trials"));
  auto resumed = OpenOrCreateCampaign(db, same, kModel);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  EXPECT_TRUE(resumed.value().resumed);
}

TEST(OpenOrCreateCampaign, ConfigOfAnotherCampaignIsRefused) {
  ScratchDir dir;
  const std::string db = dir.File("c.db");
  ASSERT_TRUE(OpenOrCreateCampaign(db, std::string("trials"), kModel).ok());
  std::string text(PresetText("trials"));
  text.replace(text.find("runs_per_trial = 2"), 18, "runs_per_trial = 3");
  const std::string other = WriteFile(dir, "other.toml", text);
  auto refused = OpenOrCreateCampaign(db, other, kModel);
  ASSERT_FALSE(refused.ok());
  EXPECT_TRUE(Contains(refused.status().message(), "another config"));
  EXPECT_TRUE(Contains(refused.status().message(), other));
  EXPECT_TRUE(Contains(refused.status().message(), db));
  auto paper = OpenOrCreateCampaign(db, std::string("paper"), kModel);
  ASSERT_FALSE(paper.ok());
  EXPECT_TRUE(Contains(paper.status().message(), "another config"));
  // The database is unchanged: it still resumes as the trials campaign.
  auto resumed = OpenOrCreateCampaign(db, std::nullopt, kModel);
  ASSERT_TRUE(resumed.ok());
  EXPECT_EQ(resumed.value().runs.size(), 28u);
}

TEST(OpenOrCreateCampaign, AnotherRobotModelIsRefused) {
  ScratchDir dir;
  const std::string db = dir.File("c.db");
  ASSERT_TRUE(OpenOrCreateCampaign(db, std::string("trials"), kModel).ok());
  for (const std::optional<std::string>& config :
       {std::optional<std::string>(), std::optional<std::string>("trials")}) {
    auto refused = OpenOrCreateCampaign(db, config, {"model-bbbb", "numerics-aaaa"});
    ASSERT_FALSE(refused.ok());
    EXPECT_TRUE(Contains(refused.status().message(), "robot model"));
    EXPECT_TRUE(Contains(refused.status().message(), kModel.model));
    EXPECT_TRUE(Contains(refused.status().message(), "model-bbbb"));
  }
}

// A fingerprint of the open choices the variants preset sets (enough to tell its variants apart).
std::string TestFingerprint(const ModelParameters& m) {
  return "fp " + std::to_string(m.back_sensor_x) + " " + std::to_string(m.claw_base_x) + " " +
         std::to_string(m.claw_base_z) + " " + std::to_string(m.claw_friction) + " " +
         std::to_string(m.ground_friction) + " " + std::to_string(m.servo_gain) + " " +
         std::to_string(static_cast<int>(m.fitness_form)) + " " + std::to_string(m.still_window_steps);
}

TEST(CheckResumable, TheModelAndEachVariantMustBeThisChainlabs) {
  auto config = LoadCampaignConfig("variants");
  ASSERT_TRUE(config.ok()) << config.status().message();
  CampaignRecord record;
  record.model_fingerprint = "model-aaaa";
  record.config_toml = FormatCampaignConfig(config.value());
  std::vector<std::string> recorded;
  for (int v = 0; v < config.value().variant_count(); ++v) {
    recorded.push_back(TestFingerprint(VariantConfig(config.value(), v).model));
  }
  ASSERT_GE(recorded.size(), 2u);
  ASSERT_NE(recorded[0], recorded[1]) << "the test's fingerprint does not tell the variants apart";
  EXPECT_TRUE(CheckResumable(record, recorded, "model-aaaa", TestFingerprint, "c.db").ok());

  const Status model = CheckResumable(record, recorded, "model-bbbb", TestFingerprint, "c.db");
  ASSERT_FALSE(model.ok());
  EXPECT_TRUE(Contains(model.message(), "database 'c.db' was made with robot model model-aaaa"));
  EXPECT_TRUE(Contains(model.message(), "this chainlab simulates model-bbbb"));

  recorded[1] = "fp older";
  const Status variant = CheckResumable(record, recorded, "model-aaaa", TestFingerprint, "c.db");
  ASSERT_FALSE(variant.ok());
  EXPECT_TRUE(Contains(variant.message(), "variant '" + VariantName(config.value(), 1) + "'"));
  EXPECT_TRUE(Contains(variant.message(), "fp older"));
  // Without a fingerprinter the variants are not checked (the commands that only read a campaign).
  EXPECT_TRUE(CheckResumable(record, recorded, "model-aaaa", {}, "c.db").ok());
}

TEST(OpenOrCreateCampaign, BadConfigIsReportedBeforeTouchingTheDatabase) {
  ScratchDir dir;
  const std::string db = dir.File("c.db");
  const std::string bad = WriteFile(dir, "bad.toml", "[campaign]\nname = \"x\"\n");
  auto refused = OpenOrCreateCampaign(db, bad, kModel);
  ASSERT_FALSE(refused.ok());
  EXPECT_TRUE(Contains(refused.status().message(), bad));
  EXPECT_FALSE(std::filesystem::exists(db));
}

TEST(OpenExistingCampaign, MissingPathIsAnErrorAndCreatesNothing) {
  ScratchDir dir;
  const std::string db = dir.File("missing.db");
  auto open = OpenExistingCampaign(db);
  ASSERT_FALSE(open.ok());
  EXPECT_TRUE(Contains(open.status().message(), db));
  EXPECT_FALSE(std::filesystem::exists(db));
}

TEST(OpenExistingCampaign, DatabaseWithoutCampaignIsAnError) {
  ScratchDir dir;
  const std::string db = dir.File("empty.db");
  ASSERT_TRUE(Store::Open(db).ok());
  auto open = OpenExistingCampaign(db);
  ASSERT_FALSE(open.ok());
  EXPECT_TRUE(Contains(open.status().message(), "no campaign"));
}

TEST(OpenExistingCampaign, OpensACreatedCampaign) {
  ScratchDir dir;
  const std::string db = dir.File("c.db");
  ASSERT_TRUE(OpenOrCreateCampaign(db, std::string("paper"), kModel).ok());
  auto open = OpenExistingCampaign(db);
  ASSERT_TRUE(open.ok()) << open.status().message();
  EXPECT_TRUE(open.value().resumed);
  EXPECT_EQ(open.value().config.name, "paper");
  EXPECT_EQ(open.value().runs.size(), 1400u);
}

}  // namespace
}  // namespace chainlab
