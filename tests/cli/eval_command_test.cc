// `chainlab eval` (worker/eval_command.h), run as a separate process: its JSON output, its exit
// codes and error messages on bad input, and the genome file round trip.
// (The test drives the built binary, and compares it with worker/evaluate.h in process.)

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/integration/process_harness.h"
#include "worker/evaluate.h"
#include "worker/ode_runtime.h"
#include "worker/scripted.h"

namespace chainlab {
namespace {

using itest::ReadFile;
using itest::RunChainlab;
using itest::RunResult;
using itest::TempDir;
using itest::WriteFile;

void ExpectBadInput(const RunResult& r, const std::string& named) {
  EXPECT_EQ(r.code(), 2) << r.err;
  EXPECT_NE(r.err.find("chainlab eval: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(EvalCommand, ScriptedLiftPrintsOneJsonObjectWithSuccess) {
  const RunResult r = RunChainlab({"eval", "--scripted", "lift", "--json"});
  ASSERT_EQ(r.code(), 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_object());
  for (const char* key :
       {"fitness", "success", "steps", "early_stopped", "exploded", "displacement", "genome_size", "cpu_seconds"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["success"], true);
  EXPECT_GT(j["fitness"].get<double>(), 1.825);
  EXPECT_EQ(j["steps"], 400);
  EXPECT_EQ(j["genome_size"], 209);
  EXPECT_EQ(j["exploded"], false);
  EXPECT_GE(j["cpu_seconds"].get<double>(), 0.0);
}

TEST(EvalCommand, ScriptedFig1TakesProbeParametersAndReportsWhereItStoppedAndGripped) {
  const RunResult r = RunChainlab({"eval", "--scripted", "fig1", "--distance", "2.8", "--probe", "near=0.62",
                                   "--probe", "lower_steps=300", "--json"});
  ASSERT_EQ(r.code(), 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["controller"], "scripted fig1");
  EXPECT_EQ(j["steps_requested"], 3000);
  EXPECT_EQ(j["success"], true);
  const nlohmann::json& probe = j["probe"];
  EXPECT_NE(probe["parameters"].get<std::string>().find("near=0.62"), std::string::npos);
  EXPECT_NE(probe["parameters"].get<std::string>().find("lower_steps=300"), std::string::npos);
  EXPECT_EQ(probe["final_phase"], "swing");
  EXPECT_GT(probe["measures"]["first_grip_step"].get<int>(), probe["stop_step"].get<int>());
  EXPECT_LT(probe["measures"]["target_tilt_before_grip"].get<double>(), 5.0);
}

TEST(EvalCommand, ProbeParametersAreRefusedByNameAndOnlyGoWithFig1) {
  ExpectBadInput(RunChainlab({"eval", "--scripted", "lift", "--probe", "near=0.6"}), "--probe goes with --scripted fig1");
  ExpectBadInput(RunChainlab({"eval", "--scripted", "fig1", "--probe", "neer=0.6"}), "neer");
  ExpectBadInput(RunChainlab({"eval", "--scripted", "fig1", "--probe", "near=2"}), "near");
}

TEST(EvalCommand, SetGivesOneEvaluationAVariantsOpenChoices) {
  const RunResult plain = RunChainlab({"eval", "--scripted", "lift", "--json"});
  const RunResult moved = RunChainlab({"eval", "--scripted", "lift", "--json", "--set", "model.back_sensor_x=0.9"});
  ASSERT_EQ(plain.code(), 0) << plain.err;
  ASSERT_EQ(moved.code(), 0) << moved.err;
  const nlohmann::json a = nlohmann::json::parse(plain.out), b = nlohmann::json::parse(moved.out);
  EXPECT_LT(b["fitness"].get<double>(), a["fitness"].get<double>()) << "the back sensor further back reads less";
  EXPECT_NE(a["model_fingerprint"], b["model_fingerprint"]);
  ASSERT_TRUE(InitOde().ok());
  ModelParameters m;
  m.back_sensor_x = 0.9;
  auto controller = MakeScriptedController(ScriptedBehaviour::kLift, Morphology::kQuadruped, NeuronLayout::kStandard);
  EXPECT_EQ(b["fitness"].get<double>(),
            Simulate(BuildRobotModel(Morphology::kQuadruped, m), NeuronLayout::kStandard, *controller, 0.0, 400, 0,
                     TouchRule::kTargetOnly)
                .fitness);
  ExpectBadInput(RunChainlab({"eval", "--scripted", "lift", "--set", "model.back_sensor_x=9"}), "model.back_sensor_x");
  ExpectBadInput(RunChainlab({"eval", "--scripted", "lift", "--set", "rules.layout=compact"}), "rules.layout");
  ExpectBadInput(RunChainlab({"eval", "--scripted", "lift", "--set", "model.nothing=1"}), "model.nothing");
  ExpectBadInput(RunChainlab({"eval", "--scripted", "lift", "--variant", "x"}), "--variant and --db");
}

TEST(EvalCommand, ScriptedLiftMatchesInProcessSimulation) {
  const RunResult r = RunChainlab({"eval", "--scripted", "lift", "--json", "--morphology", "hexapod"});
  ASSERT_EQ(r.code(), 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(InitOde().ok());
  auto controller = MakeScriptedController(ScriptedBehaviour::kLift, Morphology::kHexapod, NeuronLayout::kStandard);
  const EvaluationResult in_process =
      Simulate(Morphology::kHexapod, NeuronLayout::kStandard, *controller, 0.0, 400, 0, TouchRule::kTargetOnly);
  EXPECT_EQ(j["fitness"].get<double>(), in_process.fitness);
  EXPECT_EQ(j["displacement"].get<double>(), in_process.displacement);
  EXPECT_EQ(j["first_success_step"].get<int>(), in_process.first_success_step);
  EXPECT_EQ(j["genome_size"], 345);
}

TEST(EvalCommand, HumanSummaryWithoutJson) {
  const RunResult r = RunChainlab({"eval", "--seed", "3", "--steps", "20"});
  ASSERT_EQ(r.code(), 0) << r.err;
  EXPECT_NE(r.out.find("fitness"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("genome size   209"), std::string::npos) << r.out;
}

TEST(EvalCommand, UnknownMorphologyExits2NamingIt) {
  ExpectBadInput(RunChainlab({"eval", "--seed", "1", "--morphology", "octopod", "--json"}), "octopod");
}

TEST(EvalCommand, UnknownScriptedBehaviourExits2NamingIt) {
  ExpectBadInput(RunChainlab({"eval", "--scripted", "jump", "--json"}), "jump");
}

TEST(EvalCommand, MissingGenomeFileExits2NamingThePath) {
  ExpectBadInput(RunChainlab({"eval", "--genome", "/nonexistent/file", "--json"}), "/nonexistent/file");
}

TEST(EvalCommand, GenomeFileOfWrongSizeExits2NamingTheCount) {
  TempDir dir;
  const std::string path = dir.File("short.genome");
  std::ostringstream text;
  text << "# 208 genes, one short\n";
  for (int i = 0; i < 208; ++i) text << (i < 11 ? "0.3" : "0.5") << (i % 10 == 9 ? "\n" : " ");
  WriteFile(path, text.str());
  ExpectBadInput(RunChainlab({"eval", "--genome", path, "--json"}), "has 208 genes");
}

TEST(EvalCommand, BadDistanceAndStepsExit2) {
  ExpectBadInput(RunChainlab({"eval", "--seed", "1", "--distance", "-1", "--json"}), "distance");
  ExpectBadInput(RunChainlab({"eval", "--seed", "1", "--steps", "0", "--json"}), "steps");
  ExpectBadInput(RunChainlab({"eval", "--scripted", "lift", "--steps", "0", "--json"}), "steps");
  ExpectBadInput(RunChainlab({"eval", "--scripted", "lift", "--distance", "-1", "--json"}), "distance");
}

TEST(EvalCommand, WrittenGenomeEvaluatesToTheSameResult) {
  TempDir dir;
  const std::string path = dir.File("seed5.genome");
  const RunResult seeded = RunChainlab({"eval", "--seed", "5", "--json", "--write-genome", path});
  ASSERT_EQ(seeded.code(), 0) << seeded.err;
  ASSERT_FALSE(ReadFile(path).empty());
  const RunResult from_file = RunChainlab({"eval", "--genome", path, "--json"});
  ASSERT_EQ(from_file.code(), 0) << from_file.err;
  nlohmann::json a = nlohmann::json::parse(seeded.out), b = nlohmann::json::parse(from_file.out);
  EXPECT_EQ(a["fitness"].get<double>(), b["fitness"].get<double>());
  // Everything but the CPU time and the description of where the genome came from.
  EXPECT_NE(a["controller"], b["controller"]);
  for (nlohmann::json* j : {&a, &b}) {
    j->erase("cpu_seconds");
    j->erase("controller");
  }
  EXPECT_EQ(a.dump(), b.dump());
  // A different seed gives a different genome, so the comparison above could fail.
  const RunResult other = RunChainlab({"eval", "--seed", "6", "--json"});
  ASSERT_EQ(other.code(), 0) << other.err;
  EXPECT_NE(nlohmann::json::parse(other.out)["fitness"], nlohmann::json::parse(seeded.out)["fitness"]);
}

TEST(EvalCommand, NoSourceExits2) { ExpectBadInput(RunChainlab({"eval", "--json"}), "exactly one"); }

TEST(EvalCommand, TwoSourcesExit2) {
  ExpectBadInput(RunChainlab({"eval", "--seed", "1", "--scripted", "lift", "--json"}), "exactly one");
  ExpectBadInput(RunChainlab({"eval", "--seed", "1", "--genome", "/tmp/whatever", "--json"}), "exactly one");
}

TEST(EvalCommand, UnwritableTraceExits1) {
  const RunResult r =
      RunChainlab({"eval", "--seed", "1", "--steps", "5", "--json", "--trace", "/nonexistent-dir/t.csv"});
  EXPECT_EQ(r.code(), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent-dir/t.csv"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace chainlab
