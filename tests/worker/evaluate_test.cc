// One evaluation (worker/evaluate.h): determinism in one process and across processes, input
// validation, explosion handling, ODE's error handler, the early stop, and the trace CSV.
#include "worker/evaluate.h"

#include <gtest/gtest.h>
#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "common/genome.h"
#include "common/rng.h"
#include "tests/integration/process_harness.h"
#include "worker/fitness.h"
#include "worker/ode_runtime.h"
#include "worker/robot_model.h"
#include "worker/scripted.h"

namespace chainlab {
namespace {

using itest::ReadFile;
using itest::RunChainlab;
using itest::RunResult;
using itest::TempDir;

Genome RandomGenomeFor(Morphology m, std::uint64_t seed, NeuronLayout layout = NeuronLayout::kStandard) {
  Rng rng(seed);
  return RandomGenome(GenomeShape::For(m, layout), PaperRanges(), rng);
}

EvaluationInput InputFor(Morphology m, std::uint64_t genome_seed, double d, int steps) {
  EvaluationInput input;
  input.morphology = m;
  input.genome = RandomGenomeFor(m, genome_seed);
  input.target_distance = d;
  input.steps = steps;
  input.seed = genome_seed;
  return input;
}

void ExpectSameResult(const EvaluationResult& a, const EvaluationResult& b) {
  EXPECT_EQ(a.fitness, b.fitness);
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.first_success_step, b.first_success_step);
  EXPECT_EQ(a.steps_simulated, b.steps_simulated);
  EXPECT_EQ(a.early_stopped, b.early_stopped);
  EXPECT_EQ(a.exploded, b.exploded);
  EXPECT_EQ(a.explosion, b.explosion);
  EXPECT_EQ(a.displacement, b.displacement);
  EXPECT_EQ(a.ode_messages, b.ode_messages);
}

bool SameBits(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }

class EvaluateTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(InitOde().ok()) << InitOde().message(); }
};

// ---- Determinism -----------------------------------------------------------------------------

TEST_F(EvaluateTest, DeterministicWithinOneProcess) {
  EvaluationInput input;
  input.morphology = Morphology::kQuadruped;
  input.genome = RandomGenomeFor(Morphology::kQuadruped, 7);
  input.target_distance = 0.5;
  input.steps = 300;
  input.seed = 7;
  Trace trace_a, trace_b;
  SimulationOptions options_a, options_b;
  options_a.trace = &trace_a;
  options_b.trace = &trace_b;
  const auto a = Evaluate(input, options_a);
  // Something else in between, so that leftover state would show.
  ASSERT_TRUE(Evaluate(InputFor(Morphology::kHexapod, 3, 1.0, 50)).ok());
  const auto b = Evaluate(input, options_b);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(b.ok()) << b.status().message();
  ExpectSameResult(a.value(), b.value());
  EXPECT_GT(a.value().steps_simulated, 0);

  EXPECT_EQ(trace_a.body_names, trace_b.body_names);
  EXPECT_EQ(trace_a.joint_names, trace_b.joint_names);
  ASSERT_EQ(trace_a.rows.size(), trace_b.rows.size());
  ASSERT_EQ(trace_a.rows.size(), static_cast<std::size_t>(a.value().steps_simulated));
  for (std::size_t k = 0; k < trace_a.rows.size(); ++k) {
    const Trace::Row& ra = trace_a.rows[k];
    const Trace::Row& rb = trace_b.rows[k];
    ASSERT_EQ(ra.step, rb.step);
    ASSERT_TRUE(SameBits(ra.sensors.data(), rb.sensors.data(), ra.sensors.size())) << "step " << k;
    ASSERT_EQ(ra.desired_angles.size(), rb.desired_angles.size());
    ASSERT_TRUE(SameBits(ra.desired_angles.data(), rb.desired_angles.data(), ra.desired_angles.size())) << "step " << k;
    ASSERT_EQ(ra.poses.size(), rb.poses.size());
    for (std::size_t p = 0; p < ra.poses.size(); ++p) {
      ASSERT_TRUE(SameBits(ra.poses[p].position, rb.poses[p].position, 3)) << "step " << k << " body " << p;
      ASSERT_TRUE(SameBits(ra.poses[p].quaternion, rb.poses[p].quaternion, 4)) << "step " << k << " body " << p;
    }
  }
}

TEST_F(EvaluateTest, DifferentGenomesGiveDifferentTraces) {
  // The determinism test above must be able to fail: two genomes do not give the same motion.
  const auto a = Evaluate(InputFor(Morphology::kQuadruped, 7, 0.5, 100));
  const auto b = Evaluate(InputFor(Morphology::kQuadruped, 8, 0.5, 100));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a.value().displacement, b.value().displacement);
}

nlohmann::json ParseWithoutCpu(const std::string& out) {
  nlohmann::json j = nlohmann::json::parse(out);
  j.erase("cpu_seconds");
  return j;
}

void ExpectDeterministicAcrossProcesses(const std::string& morphology) {
  TempDir dir;
  const std::string a_csv = dir.File("a.csv"), b_csv = dir.File("b.csv");
  const std::vector<std::string> args{"eval", "--seed",       "11",       "--json", "--steps",
                                      "300",  "--morphology", morphology, "--trace"};
  auto with_trace = [&args](const std::string& csv) {
    std::vector<std::string> all = args;
    all.push_back(csv);
    return all;
  };
  const RunResult a = RunChainlab(with_trace(a_csv));
  const RunResult b = RunChainlab(with_trace(b_csv));
  ASSERT_EQ(a.code(), 0) << a.err;
  ASSERT_EQ(b.code(), 0) << b.err;
  const nlohmann::json ja = ParseWithoutCpu(a.out), jb = ParseWithoutCpu(b.out);
  EXPECT_FALSE(ja.contains("cpu_seconds"));
  EXPECT_TRUE(ja.contains("fitness"));
  EXPECT_EQ(ja, jb);
  EXPECT_EQ(ja.dump(), jb.dump());
  const std::string csv_a = ReadFile(a_csv), csv_b = ReadFile(b_csv);
  ASSERT_FALSE(csv_a.empty());
  EXPECT_TRUE(csv_a == csv_b) << "trace files differ (" << csv_a.size() << " vs " << csv_b.size() << " bytes)";
  // One header line and one line per simulated step.
  const long lines = std::count(csv_a.begin(), csv_a.end(), '\n');
  EXPECT_EQ(lines, 1 + ja["steps"].get<long>());
}

TEST(EvaluateAcrossProcesses, QuadrupedIsDeterministic) { ExpectDeterministicAcrossProcesses("quadruped"); }
TEST(EvaluateAcrossProcesses, HexapodIsDeterministic) { ExpectDeterministicAcrossProcesses("hexapod"); }

// ---- Input validation --------------------------------------------------------------------------

TEST_F(EvaluateTest, RejectsGenomeOfWrongSize) {
  EvaluationInput input = InputFor(Morphology::kQuadruped, 1, 0, 100);
  input.genome.genes().pop_back();  // 208 genes
  const auto r = Evaluate(input);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("208"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("209"), std::string::npos) << r.status().message();

  // A quadruped genome given to the hexapod.
  EvaluationInput wrong = InputFor(Morphology::kQuadruped, 1, 0, 100);
  wrong.morphology = Morphology::kHexapod;
  const auto h = Evaluate(wrong);
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.status().message().find("345"), std::string::npos) << h.status().message();
}

TEST_F(EvaluateTest, RejectsNaNGene) {
  EvaluationInput input = InputFor(Morphology::kQuadruped, 1, 0, 100);
  input.genome.genes()[17] = std::numeric_limits<double>::quiet_NaN();
  const auto r = Evaluate(input);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("gene 17"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("NaN"), std::string::npos) << r.status().message();
}

TEST_F(EvaluateTest, RejectsOutOfRangeTau) {
  EvaluationInput input = InputFor(Morphology::kQuadruped, 1, 0, 100);
  input.genome.tau(3) = 5.0;
  const auto r = Evaluate(input);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("tau"), std::string::npos) << r.status().message();
  EXPECT_NE(r.status().message().find("gene 3"), std::string::npos) << r.status().message();
}

TEST_F(EvaluateTest, RejectsBadTargetDistance) {
  for (double d : {-0.01, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    const auto r = Evaluate(InputFor(Morphology::kQuadruped, 1, d, 100));
    ASSERT_FALSE(r.ok()) << d;
    EXPECT_NE(r.status().message().find("distance"), std::string::npos) << r.status().message();
  }
  EXPECT_TRUE(Evaluate(InputFor(Morphology::kQuadruped, 1, 0.0, 10)).ok());
}

TEST_F(EvaluateTest, RejectsNonPositiveSteps) {
  for (int steps : {0, -5}) {
    const auto r = Evaluate(InputFor(Morphology::kQuadruped, 1, 0, steps));
    ASSERT_FALSE(r.ok()) << steps;
    EXPECT_NE(r.status().message().find("steps"), std::string::npos) << r.status().message();
  }
  const auto one = Evaluate(InputFor(Morphology::kQuadruped, 1, 0, 1));
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one.value().steps_simulated, 1);
}

// ---- Explosions and ODE errors ------------------------------------------------------------------

EvaluationResult EvaluateWithFault(std::function<void(RobotWorld&, int)> fault) {
  SimulationOptions options;
  options.inject_fault = std::move(fault);
  const auto r = Evaluate(InputFor(Morphology::kQuadruped, 2, 0.0, 100), options);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? r.value() : EvaluationResult{};
}

void ExpectExplodedAt(const EvaluationResult& r, int steps) {
  EXPECT_TRUE(r.exploded);
  EXPECT_EQ(r.fitness, 0.0);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.first_success_step, -1);
  EXPECT_EQ(r.steps_simulated, steps);
  EXPECT_FALSE(r.explosion.empty());
  EXPECT_TRUE(std::isfinite(r.displacement));
  EXPECT_FALSE(r.early_stopped);
}

TEST_F(EvaluateTest, InjectedNaNVelocityExplodes) {
  const int main_body = RobotModelFor(Morphology::kQuadruped).main_body;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const EvaluationResult r = EvaluateWithFault([&](RobotWorld& world, int step) {
    if (step == 10) dBodySetLinearVel(world.body(main_body), nan, 0, 0);
  });
  std::cout << "NaN velocity: " << r.explosion << " after " << r.steps_simulated << " steps\n";
  // Either ODE itself fails inside step 10 (its assertion handler throws OdeFatalError, and the
  // failed step is not counted: 10 steps), or the step completes and the integrity check finds the
  // NaN state (11 steps). Debian's libode asserts ("bSafeNormalize4Fault").
  if (r.explosion.rfind("ODE", 0) == 0) {
    ExpectExplodedAt(r, 10);
  } else {
    ExpectExplodedAt(r, 11);
    EXPECT_NE(r.explosion.find("not finite"), std::string::npos) << r.explosion;
  }
}

TEST_F(EvaluateTest, InjectedHighSpeedExplodes) {
  // Every robot part flung upward at 200 m/s: still above the 100 m/s bound after the step. (A kick
  // to the main body alone does not do: the joints share its momentum out, under the bound.)
  const int parts = static_cast<int>(RobotModelFor(Morphology::kQuadruped).parts.size());
  const EvaluationResult r = EvaluateWithFault([&](RobotWorld& world, int step) {
    if (step != 10) return;
    for (int b = 0; b < parts; ++b) dBodySetLinearVel(world.body(b), 0, 0, 200);
  });
  ExpectExplodedAt(r, 11);
  EXPECT_NE(r.explosion.find("speed"), std::string::npos) << r.explosion;
  EXPECT_NE(r.explosion.find("main_body"), std::string::npos) << r.explosion;
  std::cout << "200 m/s: " << r.explosion << "\n";
}

TEST_F(EvaluateTest, AnOdeFailureLeavesLaterEvaluationsUnchanged) {
  const EvaluationInput input = InputFor(Morphology::kQuadruped, 9, 0.0, 120);
  const auto before = Evaluate(input);
  const int main_body = RobotModelFor(Morphology::kQuadruped).main_body;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const EvaluationResult faulty = EvaluateWithFault([&](RobotWorld& world, int step) {
    if (step == 3) dBodySetAngularVel(world.body(main_body), nan, nan, nan);
  });
  EXPECT_TRUE(faulty.exploded);
  const auto after = Evaluate(input);
  ASSERT_TRUE(before.ok() && after.ok());
  ExpectSameResult(before.value(), after.value());
}

TEST_F(EvaluateTest, WithoutFaultTheSameGenomeDoesNotExplode) {
  const EvaluationResult r = EvaluateWithFault([](RobotWorld&, int) {});
  EXPECT_FALSE(r.exploded) << r.explosion;
  EXPECT_TRUE(r.explosion.empty());
  EXPECT_GT(r.fitness, 0.0);
}

TEST_F(EvaluateTest, OdeErrorDuringSimulationEndsItAsExploded) {
  const EvaluationResult r = EvaluateWithFault([](RobotWorld&, int step) {
    if (step == 5) dError(7, "injected failure %s", "here");
  });
  ExpectExplodedAt(r, 5);  // the step that raised the error is not counted
  EXPECT_NE(r.explosion.find("injected failure here"), std::string::npos) << r.explosion;
}

TEST(OdeRuntime, ErrorHandlerThrowsInsteadOfAborting) {
  ASSERT_TRUE(InitOde().ok());
  EXPECT_THROW(dError(1, "boom %d", 3), OdeFatalError);
  try {
    dError(1, "boom %d", 3);
    FAIL() << "dError returned";
  } catch (const OdeFatalError& e) {
    EXPECT_NE(std::string(e.what()).find("boom 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(dDebug(2, "debug %s", "x"), OdeFatalError);
}

TEST(OdeRuntime, MessagesAreCountedOnlyInsideALogScope) {
  ASSERT_TRUE(InitOde().ok());
  dMessage(3, "dropped");  // no log: dropped silently
  OdeMessageLog log;
  {
    ScopedOdeMessageLog scope(&log);
    dMessage(3, "first %d", 1);
    dMessage(3, "second");
  }
  dMessage(3, "after");
  EXPECT_EQ(log.count, 2);
  EXPECT_NE(log.first.find("first 1"), std::string::npos) << log.first;
}

// ---- Early stop -------------------------------------------------------------------------------

// Holds every joint at angle 0: legs 0.5, claw base -lo/(hi-lo) = 1/121, arms and tips 1 (open).
class HoldStill : public Controller {
 public:
  explicit HoldStill(Morphology m) : legs_(LegCount(m) * kMotorsPerLeg) {}
  void Act(int, const SensorValues&, double, std::span<double> o) override {
    for (int i = 0; i < legs_; ++i) o[i] = 0.5;
    o[legs_] = 1.0 / 121.0;
    o[legs_ + 1] = 1.0;
    o[legs_ + 2] = 1.0;
  }

 private:
  int legs_;
};

TEST_F(EvaluateTest, StillRobotStopsEarlyAndKeepsItsFitness) {
  for (Morphology m : {Morphology::kQuadruped, Morphology::kHexapod}) {
    HoldStill controller(m);
    const EvaluationResult r = Simulate(m, NeuronLayout::kStandard, controller, 0.0, 2000, 0, TouchRule::kTargetOnly);
    EXPECT_TRUE(r.early_stopped) << MorphologyName(m);
    EXPECT_LT(r.steps_simulated, 2000) << MorphologyName(m);
    EXPECT_GE(r.steps_simulated, 50) << MorphologyName(m);  // at least the stillness window
    EXPECT_GT(r.fitness, 0.5) << MorphologyName(m);         // the tips start near the target
    EXPECT_LT(r.fitness, 1.0) << MorphologyName(m);
    EXPECT_FALSE(r.success);
    EXPECT_FALSE(r.exploded) << r.explosion;
    std::cout << MorphologyName(m) << " held still: stopped after " << r.steps_simulated << " steps, fitness "
              << r.fitness << "\n";
  }
}

TEST_F(EvaluateTest, NoEarlyStopOnceSucceeded) {
  // The scripted lift holds the target still on the robot's back after its first success: the
  // evaluation runs to its end, the robot's stillness notwithstanding.
  auto lift = MakeScriptedController(ScriptedBehaviour::kLift, Morphology::kQuadruped, NeuronLayout::kStandard);
  const EvaluationResult r =
      Simulate(Morphology::kQuadruped, NeuronLayout::kStandard, *lift, 0.0, 2000, 0, TouchRule::kTargetOnly);
  EXPECT_TRUE(r.success);
  EXPECT_FALSE(r.early_stopped);
  EXPECT_EQ(r.steps_simulated, 2000);
}

// ---- Trace CSV -------------------------------------------------------------------------------

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  return cells;
}

TEST_F(EvaluateTest, TraceCsvHasHeaderAndOneRowPerStep) {
  for (Morphology m : {Morphology::kQuadruped, Morphology::kHexapod}) {
    Trace trace;
    SimulationOptions options;
    options.trace = &trace;
    const auto r = Evaluate(InputFor(m, 4, 1.0, 60), options);
    ASSERT_TRUE(r.ok());
    const RobotModel& model = RobotModelFor(m);
    ASSERT_EQ(trace.rows.size(), static_cast<std::size_t>(r.value().steps_simulated));
    ASSERT_EQ(trace.body_names.size(), model.parts.size() + 1);
    EXPECT_EQ(trace.body_names.back(), "target");
    ASSERT_EQ(trace.joint_names.size(), model.joints.size());
    // Row 0 holds the rest pose: the poses are read before the step's physics.
    for (std::size_t p = 0; p < model.parts.size(); ++p) {
      EXPECT_EQ(trace.rows[0].poses[p].position[0], model.parts[p].centre.x) << model.parts[p].name;
      EXPECT_EQ(trace.rows[0].poses[p].position[2], model.parts[p].centre.z) << model.parts[p].name;
    }

    TempDir dir;
    const std::string path = dir.File("trace.csv");
    ASSERT_TRUE(WriteTraceCsv(trace, path).ok());
    std::stringstream csv(ReadFile(path));
    std::string line;
    ASSERT_TRUE(std::getline(csv, line));
    const std::vector<std::string> header = SplitCsv(line);
    const std::size_t feet = static_cast<std::size_t>(LegCount(m));
    ASSERT_EQ(trace.foot_names.size(), feet);
    const std::size_t columns = 2 + kSensorCount + model.joints.size() + 7 * (model.parts.size() + 1) + feet;
    EXPECT_EQ(header.size(), columns);
    EXPECT_EQ(header[0], "step");
    EXPECT_EQ(header[7], "distance_back");
    EXPECT_EQ(header[columns - feet], "contact_" + trace.foot_names[0]);
    EXPECT_EQ(header.back(), "contact_" + trace.foot_names.back());
    int rows = 0;
    while (std::getline(csv, line)) {
      const std::vector<std::string> cells = SplitCsv(line);
      ASSERT_EQ(cells.size(), header.size()) << "row " << rows;
      EXPECT_EQ(std::stoi(cells[0]), rows);
      // Sensors are printed so that they read back bit for bit.
      for (int s = 0; s < kSensorCount; ++s) {
        EXPECT_EQ(std::strtod(cells[2 + s].c_str(), nullptr), trace.rows[rows].sensors[s]);
      }
      ++rows;
    }
    EXPECT_EQ(rows, r.value().steps_simulated);
  }
}

TEST_F(EvaluateTest, TraceCsvToUnwritablePathIsAnIoError) {
  Trace trace;
  const Status s = WriteTraceCsv(trace, "/nonexistent-dir/trace.csv");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), Status::Code::kIoError);
  EXPECT_NE(s.message().find("/nonexistent-dir/trace.csv"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace chainlab
