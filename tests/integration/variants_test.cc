// Variants (docs/config.md, "Variants"): real masters and workers run small campaigns of variants;
// each run's own lineage (`chainlab status --run-hashes`: its rows without its run id) must be the
// same run's (its place and variant) in every campaign that holds it, however it got there: created
// with four variants at once; created with three, SIGKILLed, resumed and grown by the fourth; a
// campaign of one variant alone; and, for the variant that sets nothing, a campaign without variants.
#include <gtest/gtest.h>

#include <map>
#include <sstream>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

// A small campaign: the quadruped at two trials, 2 runs each, with `variants` ([[variants]] tables).
std::string VariantsConfig(const std::string& variants) {
  return "[campaign]\nname = \"variants\"\nseed = 11\nregimes = [\"quadruped\"]\ninitial_distances = [0.0, 1.0]\n"
         "runs_per_trial = 2\n[budget]\nunit = \"steps\"\nper_run = 6000\n[scaffold]\nfailure_generations = 20\n" +
         variants;
}

const std::string kDefault = "[[variants]]\nname = \"default\"\n";
const std::string kSensor = "[[variants]]\nname = \"sensor\"\nmodel.back_sensor_x = 0.9\n";
const std::string kEase = "[[variants]]\nname = \"ease\"\nscaffold.ease_steps = 100\n";
const std::string kClaw = "[[variants]]\nname = \"claw\"\nmodel.claw_base_z = -0.35\nmodel.fitness_form = \"eqn3\"\n";

// "regime R trial T variant NAME index I" -> that run's lineage hash.
std::map<std::string, std::string> RunHashes(const std::string& db) {
  const RunResult r = RunChainlab({"status", "--db", db, "--run-hashes"}, 30s);
  EXPECT_EQ(r.code(), 0) << r.Describe();
  std::map<std::string, std::string> out;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t last = line.rfind(' ');
    if (last != std::string::npos) out[line.substr(0, last)] = line.substr(last + 1);
  }
  return out;
}

class VariantsTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper"; }

  std::string Config(const std::string& name, const std::string& variants) {
    const std::string path = dir_.File(name + ".toml");
    WriteFile(path, VariantsConfig(variants));
    return path;
  }

  void Run(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"run"};
    all.insert(all.end(), args.begin(), args.end());
    const RunResult run = RunChainlab(all, 240s);
    ASSERT_EQ(run.code(), 0) << run.Describe();
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
};

TEST_F(VariantsTest, ThreeVariantsKilledResumedAndGrownByAFourthAreTheCampaignCreatedWithFour) {
  const std::string four = Config("four", kDefault + kSensor + kEase + kClaw);
  Run({"--db", dir_.File("four.db"), "--config", four, "-j", "2", "-q"});
  const auto reference = RunHashes(dir_.File("four.db"));
  ASSERT_EQ(reference.size(), 16u) << "2 trials x 4 variants x 2 runs";
  std::set<std::string> distinct;
  for (const auto& [run, hash] : reference) distinct.insert(hash);
  EXPECT_EQ(distinct.size(), reference.size()) << "two runs made the same lineage: the variants changed nothing?";

  const std::string db = dir_.File("grown.db");
  Process first = SpawnChainlab({"run", "--db", db, "--config", Config("three", kDefault + kSensor + kEase), "-j",
                                 "2", "-q"},
                                dir_.File("first.out"), dir_.File("first.err"));
  if (!first.Wait(3s).has_value()) {
    first.Signal(SIGKILL);
    ASSERT_TRUE(first.Wait(10s).has_value());
  }
  Run({"--db", db, "-j", "2", "-q"});  // three variants to their end
  const RunResult grow = RunChainlab({"grow", "--db", db, "--config", four}, 60s);
  ASSERT_EQ(grow.code(), 0) << grow.Describe();
  EXPECT_NE(grow.out.find("grew variants: default, sensor, ease -> default, sensor, ease, claw"), std::string::npos)
      << grow.out;
  Run({"--db", db, "-j", "2", "-q"});
  EXPECT_EQ(RunHashes(db), reference) << "the grown campaign's runs differ from the campaign created with four";
  const RunResult status = RunChainlab({"status", "--db", db}, 30s);
  EXPECT_NE(status.out.find("variant claw: model.claw_base_z = -0.35, model.fitness_form = \"eqn3\""),
            std::string::npos)
      << status.out;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM variants").value_or(0), 4);
  EXPECT_EQ(QueryInt(db, "SELECT count(DISTINCT model_fingerprint) FROM variants").value_or(0), 3)
      << "default and ease share the model; sensor and claw have their own";
}

TEST_F(VariantsTest, AVariantAloneAndACampaignWithoutVariantsRunWhatTheVariantsRun) {
  const std::string db = dir_.File("four.db");
  Run({"--db", db, "--config", Config("four", kDefault + kSensor + kEase + kClaw), "-j", "2", "-q"});
  const auto all = RunHashes(db);
  Run({"--db", dir_.File("sensor.db"), "--config", Config("sensor", kSensor), "-j", "2", "-q"});
  for (const auto& [run, hash] : RunHashes(dir_.File("sensor.db"))) {
    ASSERT_TRUE(all.count(run)) << run;
    EXPECT_EQ(hash, all.at(run)) << run << ": a variant alone differs from the same variant among others";
  }
  Run({"--db", dir_.File("plain.db"), "--config", Config("plain", ""), "-j", "2", "-q"});
  const auto plain = RunHashes(dir_.File("plain.db"));
  ASSERT_EQ(plain.size(), 4u);
  for (const auto& [run, hash] : plain) {  // "... variant default ...": the variant that sets nothing
    ASSERT_TRUE(all.count(run)) << run;
    EXPECT_EQ(hash, all.at(run)) << run << ": a campaign without variants differs from its default variant";
  }
  // The paired draws: a variant that sets only the scaffold starts from the same initial genome.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM lineage a JOIN lineage b ON a.ordinal = 0 AND b.ordinal = 0 AND "
                         "a.genome = b.genome JOIN runs ra ON ra.run_id = a.run_id JOIN runs rb ON rb.run_id = "
                         "b.run_id WHERE ra.variant = 0 AND rb.variant = 2 AND ra.trial = rb.trial AND "
                         "ra.run_index = rb.run_index")
                .value_or(0),
            4)
      << "every run of 'ease' starts from the initial genome of the same run of 'default'";
}

}  // namespace
}  // namespace chainlab::itest
