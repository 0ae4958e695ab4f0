// The scripted controllers (worker/scripted.h) show that the world is solvable: the lift succeeds,
// the walk covers ground. And the back sensor's placement (rulings, "Sensors"): gripping and
// swinging the target up reaches D_back > 0.825, while poses that do not lift it never do.
#include "worker/scripted.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <span>
#include <string>
#include <tuple>

#include "worker/evaluate.h"
#include "worker/fitness.h"
#include "worker/ode_runtime.h"

namespace chainlab {
namespace {

std::string Name(Morphology m, NeuronLayout layout) {
  return std::string(MorphologyName(m)) + "_" + std::string(NeuronLayoutName(layout));
}

// The largest D_back over a trace's rows; with `touching`, only over rows where both tips touch
// (-1 if there are none).
double MaxBack(const Trace& trace, bool touching) {
  double best = -1;
  for (const Trace::Row& row : trace.rows) {
    if (touching && !BothTipsTouch(row.sensors)) continue;
    best = std::max(best, row.sensors[kDistanceBack]);
  }
  return best;
}

void ReportMaxBack(const std::string& what, double value) {
  std::cout << "max distance_back, " << what << ": " << value << "\n";
  ::testing::Test::RecordProperty("max_distance_back", std::to_string(value));
}

EvaluationResult RunScripted(ScriptedBehaviour behaviour, Morphology m, NeuronLayout layout, double d, int steps,
                             Trace* trace = nullptr) {
  auto controller = MakeScriptedController(behaviour, m, layout);
  SimulationOptions options;
  options.trace = trace;
  return Simulate(m, layout, *controller, d, steps, 0, TouchRule::kTargetOnly, options);
}

class ScriptedTest : public ::testing::TestWithParam<std::tuple<Morphology, NeuronLayout>> {
 protected:
  void SetUp() override { ASSERT_TRUE(InitOde().ok()) << InitOde().message(); }
};

TEST_P(ScriptedTest, LiftSucceedsAtZeroDistance) {
  const auto [m, layout] = GetParam();
  const EvaluationResult r =
      RunScripted(ScriptedBehaviour::kLift, m, layout, 0.0, DefaultScriptedSteps(ScriptedBehaviour::kLift));
  EXPECT_TRUE(r.success);
  EXPECT_GE(r.first_success_step, 0);
  EXPECT_GT(r.fitness, 1.825);
  EXPECT_FALSE(r.exploded) << r.explosion;
  EXPECT_FALSE(r.early_stopped);
  std::cout << Name(m, layout) << " lift: fitness " << r.fitness << ", first success at step " << r.first_success_step
            << "\n";
}

TEST_P(ScriptedTest, LiftReachesBackSensorWhileBothTipsTouch) {
  const auto [m, layout] = GetParam();
  Trace trace;
  const EvaluationResult r =
      RunScripted(ScriptedBehaviour::kLift, m, layout, 0.0, DefaultScriptedSteps(ScriptedBehaviour::kLift), &trace);
  ASSERT_FALSE(r.exploded) << r.explosion;
  const double touching = MaxBack(trace, true);
  EXPECT_GT(touching, kSuccessBackDistance);
  ReportMaxBack(Name(m, layout) + " lift while both tips touch", touching);
  // The success step of the result is a step of the trace at which the rule holds.
  ASSERT_GE(r.first_success_step, 0);
  ASSERT_LT(r.first_success_step, static_cast<int>(trace.rows.size()));
  EXPECT_TRUE(StepSucceeds(trace.rows[r.first_success_step].sensors));
  for (int k = 0; k < r.first_success_step; ++k) EXPECT_FALSE(StepSucceeds(trace.rows[k].sensors)) << k;
}

// The footfall pattern (the gait figure's data): the walk lifts every foot again and again while
// others stay down; the lift keeps the feet down most of the time (it rocks the body while the claw
// swings: the front feet leave the ground for 10-20 steps twice). Before step 25 the robot settles.
TEST_P(ScriptedTest, TheWalkAlternatesFootContactsAndTheLiftKeepsTheFeetMostlyDown) {
  const auto [m, layout] = GetParam();
  Trace walk;
  RunScripted(ScriptedBehaviour::kWalk, m, layout, 3.0, 2000, &walk);
  ASSERT_EQ(walk.foot_names.size(), static_cast<std::size_t>(LegCount(m)));
  const std::size_t feet = walk.foot_names.size();
  std::vector<int> lifts(feet, 0);
  int some_up_some_down = 0;
  for (std::size_t r = 26; r < walk.rows.size(); ++r) {
    int down = 0;
    for (std::size_t f = 0; f < feet; ++f) {
      const bool now = walk.rows[r].foot_contacts[f] != 0, before = walk.rows[r - 1].foot_contacts[f] != 0;
      down += now;
      lifts[f] += before && !now;
    }
    some_up_some_down += down > 0 && down < static_cast<int>(feet);
  }
  for (std::size_t f = 0; f < feet; ++f) EXPECT_GE(lifts[f], 3) << walk.foot_names[f] << " hardly ever stepped";
  EXPECT_GT(some_up_some_down, 40) << "the feet never alternated";
  Trace lift;
  RunScripted(ScriptedBehaviour::kLift, m, layout, 0.0, DefaultScriptedSteps(ScriptedBehaviour::kLift), &lift);
  for (std::size_t f = 0; f < lift.foot_names.size(); ++f) {
    int down = 0, rows = 0;
    for (std::size_t r = 25; r < lift.rows.size(); ++r, ++rows) down += lift.rows[r].foot_contacts[f] != 0;
    EXPECT_GE(down, rows * 8 / 10) << lift.foot_names[f] << ": down in " << down << " of " << rows << " steps";
  }
}

TEST_P(ScriptedTest, LiftFailsWhenTargetIsOutOfReach) {
  const auto [m, layout] = GetParam();
  const EvaluationResult r =
      RunScripted(ScriptedBehaviour::kLift, m, layout, 1.5, DefaultScriptedSteps(ScriptedBehaviour::kLift));
  EXPECT_FALSE(r.success);
  EXPECT_LT(r.fitness, 1.0);  // the tips never close on the target
}

INSTANTIATE_TEST_SUITE_P(Layouts, ScriptedTest,
                         ::testing::Combine(::testing::Values(Morphology::kQuadruped, Morphology::kHexapod),
                                            ::testing::Values(NeuronLayout::kStandard, NeuronLayout::kCompact)),
                         [](const auto& info) { return Name(std::get<0>(info.param), std::get<1>(info.param)); });

class ScriptedWalk : public ::testing::TestWithParam<std::tuple<Morphology, double>> {
 protected:
  void SetUp() override { ASSERT_TRUE(InitOde().ok()) << InitOde().message(); }
};

TEST_P(ScriptedWalk, MovesAtLeastOneMetreForwardIn4000Steps) {
  const auto [m, d] = GetParam();
  ASSERT_EQ(DefaultScriptedSteps(ScriptedBehaviour::kWalk), 4000);
  const EvaluationResult r = RunScripted(ScriptedBehaviour::kWalk, m, NeuronLayout::kStandard, d, 4000);
  EXPECT_FALSE(r.exploded) << r.explosion;
  EXPECT_FALSE(r.early_stopped);
  EXPECT_EQ(r.steps_simulated, 4000);
  EXPECT_GE(r.displacement, 1.0);
  std::cout << MorphologyName(m) << " walk at d=" << d << ": " << r.displacement << " m\n";
}

INSTANTIATE_TEST_SUITE_P(Distances, ScriptedWalk,
                         ::testing::Combine(::testing::Values(Morphology::kQuadruped, Morphology::kHexapod),
                                            ::testing::Values(0.0, 3.0)),
                         [](const auto& info) {
                           return std::string(MorphologyName(std::get<0>(info.param))) + "_d" +
                                  std::to_string(static_cast<int>(std::get<1>(info.param)));
                         });

// ---- No pose without lifting reaches D_back > 0.825 ------------------------------------------------

// Outputs of a pose: every hip and knee at one output, the claw base at `claw_base`, the pincers
// at `grip` (1 = open, 0 = closed), optionally swinging the claw base to 1 after `swing_after` steps.
class PoseController : public Controller {
 public:
  PoseController(Morphology m, double hip, double knee, double claw_base, double grip, int swing_after = -1)
      : legs_(LegCount(m) * kMotorsPerLeg),
        hip_(hip),
        knee_(knee),
        claw_base_(claw_base),
        grip_(grip),
        swing_after_(swing_after) {}
  void Act(int step, const SensorValues&, double, std::span<double> o) override {
    for (int i = 0; i < legs_; i += 2) {
      o[i] = hip_;
      o[i + 1] = knee_;
    }
    o[legs_] = swing_after_ >= 0 && step >= swing_after_ ? 1.0 : claw_base_;
    o[legs_ + 1] = grip_;  // arms (standard layout)
    o[legs_ + 2] = grip_;  // tips
  }

 private:
  int legs_;
  double hip_, knee_, claw_base_, grip_;
  int swing_after_;
};

constexpr double kClawBaseAtRest = 1.0 / 121.0;

class BackSensorPlacement : public ::testing::TestWithParam<Morphology> {
 protected:
  void SetUp() override { ASSERT_TRUE(InitOde().ok()) << InitOde().message(); }

  // Runs `controller` at d = 0 and returns the max D_back over the trace; prints the last row's
  // D_back and how far the main body's centre moved, to show the pose did change.
  struct Observed {
    double max_back = -1;      // max D_back over the trace
    double max_rotation = -1;  // max claw rotation sensor over the trace
  };
  Observed MaxBackOf(Controller& controller, int steps, const std::string& what) {
    Trace trace;
    SimulationOptions options;
    options.trace = &trace;
    const EvaluationResult r =
        Simulate(GetParam(), NeuronLayout::kStandard, controller, 0.0, steps, 0, TouchRule::kTargetOnly, options);
    EXPECT_FALSE(r.exploded) << r.explosion;
    EXPECT_FALSE(r.success);
    Observed seen;
    seen.max_back = MaxBack(trace, false);
    for (const Trace::Row& row : trace.rows)
      seen.max_rotation = std::max(seen.max_rotation, row.sensors[kClawRotation]);
    const BodyPose& first = trace.rows.front().poses[0];
    const BodyPose& last = trace.rows.back().poses[0];
    ReportMaxBack(std::string(MorphologyName(GetParam())) + " " + what, seen.max_back);
    std::cout << "    (" << r.steps_simulated << " steps" << (r.early_stopped ? ", stopped early" : "")
              << "; last D_back " << trace.rows.back().sensors[kDistanceBack] << ", main body moved dx "
              << last.position[0] - first.position[0] << " dz " << last.position[2] - first.position[2]
              << "; max claw rotation " << seen.max_rotation << ")\n";
    return seen;
  }
};

TEST_P(BackSensorPlacement, WalkingIntoTheTargetNeverReachesIt) {
  Trace trace;
  const EvaluationResult r =
      RunScripted(ScriptedBehaviour::kWalk, GetParam(), NeuronLayout::kStandard, 0.0, 4000, &trace);
  EXPECT_FALSE(r.exploded) << r.explosion;
  const double max_back = MaxBack(trace, false);
  ReportMaxBack(std::string(MorphologyName(GetParam())) + " walk at d=0", max_back);
  std::cout << "    (target moved "
            << trace.rows.back().poses.back().position[0] - trace.rows.front().poses.back().position[0]
            << " m forward: pushed)\n";
  EXPECT_LE(max_back, kSuccessBackDistance);
  EXPECT_FALSE(r.success);
}

TEST_P(BackSensorPlacement, CrouchingNeverReachesIt) {
  // Hips at one stop, knees at either (pincers open, claw base at rest); the target at d = 0 stays
  // between the open tips. Hips 1 lean the body back, hips 0 forward toward the target.
  for (double hip : {1.0, 0.0}) {
    for (double knee : {1.0, 0.0}) {
      PoseController crouch(GetParam(), hip, knee, kClawBaseAtRest, 1.0);
      const std::string what = "crouch (hips " + std::to_string(static_cast<int>(hip)) + ", knees " +
                               std::to_string(static_cast<int>(knee)) + ")";
      const double max_back = MaxBackOf(crouch, 600, what).max_back;
      EXPECT_LE(max_back, kSuccessBackDistance) << "hip output " << hip << ", knee output " << knee;
      EXPECT_GT(max_back, 0.0);
    }
  }
}

TEST_P(BackSensorPlacement, SwingingTheOpenClawNeverReachesIt) {
  // The lift's swing with the pincers open. It starts after 20 steps, not the lift's 60: a robot
  // holding its rest pose is still, and would be stopped early (after 50 still steps) before it.
  PoseController swing(GetParam(), 0.5, 0.5, kClawBaseAtRest, 1.0, /*swing_after=*/20);
  const Observed seen = MaxBackOf(swing, DefaultScriptedSteps(ScriptedBehaviour::kLift), "swing with open pincers");
  EXPECT_GT(seen.max_rotation, 0.9);  // the claw did swing up and back
  EXPECT_LE(seen.max_back, kSuccessBackDistance);
}

TEST_P(BackSensorPlacement, GrippingAndSwingingReachesIt) {
  // The swing above with the pincers closed is the lift: the placement tests can fail.
  PoseController lift(GetParam(), 0.5, 0.5, kClawBaseAtRest, 0.0, /*swing_after=*/60);
  Trace trace;
  SimulationOptions options;
  options.trace = &trace;
  const EvaluationResult r =
      Simulate(GetParam(), NeuronLayout::kStandard, lift, 0.0, DefaultScriptedSteps(ScriptedBehaviour::kLift), 0,
               TouchRule::kTargetOnly, options);
  EXPECT_TRUE(r.success);
  EXPECT_GT(MaxBack(trace, true), kSuccessBackDistance);
}

// The plateau analysis's forced lift (MakeLiftOnceGripped): a controller that grips at d = 0 and
// never swings fails; the same controller lifted from its grip on succeeds; one that never grips
// is left as it is.
TEST_P(BackSensorPlacement, AGripThatNeverSwingsSucceedsOnceTheLiftIsForced) {
  PoseController grip_only(GetParam(), 0.5, 0.5, kClawBaseAtRest, 0.0);
  EXPECT_FALSE(Simulate(GetParam(), NeuronLayout::kStandard, grip_only, 0.0, 400, 0, TouchRule::kTargetOnly).success);
  PoseController again(GetParam(), 0.5, 0.5, kClawBaseAtRest, 0.0);
  std::unique_ptr<Controller> forced = MakeLiftOnceGripped(again, GetParam(), NeuronLayout::kStandard);
  EXPECT_TRUE(Simulate(GetParam(), NeuronLayout::kStandard, *forced, 0.0, 400, 0, TouchRule::kTargetOnly).success);
  PoseController open(GetParam(), 0.5, 0.5, kClawBaseAtRest, 1.0);
  std::unique_ptr<Controller> never = MakeLiftOnceGripped(open, GetParam(), NeuronLayout::kStandard);
  Trace trace;
  SimulationOptions options;
  options.trace = &trace;
  EXPECT_FALSE(Simulate(GetParam(), NeuronLayout::kStandard, *never, 0.0, 400, 0, TouchRule::kTargetOnly, options).success);
  double rotation = 0;
  for (const Trace::Row& row : trace.rows) rotation = std::max(rotation, row.sensors[kClawRotation]);
  EXPECT_LT(rotation, 0.1) << "the claw was swung without a grip";
}

INSTANTIATE_TEST_SUITE_P(BothMorphologies, BackSensorPlacement,
                         ::testing::Values(Morphology::kQuadruped, Morphology::kHexapod),
                         [](const auto& info) { return std::string(MorphologyName(info.param)); });

TEST(ParseScriptedBehaviour, KnowsLiftAndWalk) {
  ASSERT_TRUE(ParseScriptedBehaviour("lift").ok());
  EXPECT_EQ(ParseScriptedBehaviour("lift").value(), ScriptedBehaviour::kLift);
  ASSERT_TRUE(ParseScriptedBehaviour("walk").ok());
  EXPECT_EQ(ParseScriptedBehaviour("walk").value(), ScriptedBehaviour::kWalk);
  EXPECT_EQ(ScriptedBehaviourName(ScriptedBehaviour::kLift), "lift");
  EXPECT_EQ(ScriptedBehaviourName(ScriptedBehaviour::kWalk), "walk");
  EXPECT_EQ(DefaultScriptedSteps(ScriptedBehaviour::kLift), 400);
}

TEST(ParseScriptedBehaviour, UnknownNameIsAnErrorNamingIt) {
  const auto r = ParseScriptedBehaviour("jump");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("jump"), std::string::npos) << r.status().message();
}

}  // namespace
}  // namespace chainlab
