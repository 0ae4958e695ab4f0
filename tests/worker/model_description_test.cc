// Tests of worker/model_description.h with the open choices (common/model_parameters.h): the
// default model's fingerprint is the one every database since model 0.2 recorded (so they all still
// open and resume), each open choice moves it, and a variant's robot is built from its choices.
#include "worker/model_description.h"

#include <gtest/gtest.h>

#include <set>

#include "worker/evaluate.h"
#include "worker/fitness.h"
#include "worker/ode_runtime.h"
#include "worker/scripted.h"

namespace chainlab {
namespace {

// chainlab 0.2 (model 0.2, e9c3dd4), before the choices were open: recorded in every database since.
constexpr const char* kModel02Fingerprint = "e144acfeef8be667";

TEST(ModelFingerprint, TheDefaultsAreModel02sFingerprint) {
  EXPECT_EQ(ModelFingerprint(), kModel02Fingerprint);
  EXPECT_EQ(ModelFingerprint(ModelParameters{}), kModel02Fingerprint);
  EXPECT_FALSE(DescribeConstants().contains("fitness_form")) << "the default's text has no new key";
}

TEST(ModelFingerprint, EveryOpenChoiceMovesIt) {
  std::set<std::string> seen = {ModelFingerprint()};
  const auto differs = [&](ModelParameters m, const char* what) {
    EXPECT_TRUE(seen.insert(ModelFingerprint(m)).second) << what << " does not change the fingerprint";
  };
  ModelParameters m;
  m = {}; m.back_sensor_x = 0.9; differs(m, "back_sensor_x");
  m = {}; m.claw_base_x = 1.7; differs(m, "claw_base_x");
  m = {}; m.claw_base_z = -0.35; differs(m, "claw_base_z");
  m = {}; m.arm_open_degrees = 40; differs(m, "arm_open_degrees");
  m = {}; m.claw_friction = 0.8; differs(m, "claw_friction");
  m = {}; m.claw_rolling_friction = 0.1; differs(m, "claw_rolling_friction");
  m = {}; m.ground_friction = 0.7; differs(m, "ground_friction");
  m = {}; m.servo_gain = 4; differs(m, "servo_gain");
  m = {}; m.strong_max_force = 150; differs(m, "strong_max_force");
  m = {}; m.claw_max_force = 40; differs(m, "claw_max_force");
  m = {}; m.still_linear_speed = 0.02; differs(m, "still_linear_speed");
  m = {}; m.still_angular_speed = 0.1; differs(m, "still_angular_speed");
  m = {}; m.still_target_change = 2e-4; differs(m, "still_target_change");
  m = {}; m.still_window_steps = 80; differs(m, "still_window_steps");
  m = {}; m.fitness_form = FitnessForm::kEqn3; differs(m, "fitness_form");
}

TEST(BuildRobotModel, AVariantsRobotFollowsItsChoicesAndTheCacheKeepsOnePerVariant) {
  ModelParameters m;
  m.back_sensor_x = 0.9;
  m.claw_base_z = -0.35;
  m.strong_max_force = 150;
  const RobotModel robot = BuildRobotModel(Morphology::kQuadruped, m);
  const RobotModel& plain = RobotModelFor(Morphology::kQuadruped);
  EXPECT_EQ(robot.back_sensor_local.x, 0.9);
  EXPECT_NEAR(robot.parts[robot.claw_base].centre.z - plain.parts[plain.claw_base].centre.z, 0.10, 1e-12);
  EXPECT_EQ(robot.joints[robot.claw_base_joint].max_force, 150);
  EXPECT_EQ(robot.target_x_at_zero, plain.target_x_at_zero) << "the mount's height leaves the d = 0 target";
  RobotModels cache;
  EXPECT_EQ(&cache.For(Morphology::kQuadruped, {}), &plain) << "the defaults are the process's model";
  const RobotModel* first = &cache.For(Morphology::kQuadruped, m);
  EXPECT_EQ(&cache.For(Morphology::kQuadruped, m), first) << "built once per variant";
  EXPECT_NE(&cache.For(Morphology::kHexapod, m), first);
}

TEST(FitnessForm, Eqn3ScoresTheBestBackDistanceOnceBothTipsTouched) {
  SensorValues far{}, touching{};
  far[kDistanceBack] = 0.9;  // the target near the back, tips not touching
  far[kDistanceLeft] = far[kDistanceRight] = 0.5;
  touching[kTouchLeft] = touching[kTouchRight] = 1;
  touching[kDistanceBack] = 0.3;
  FitnessTracker per_step, eqn3(FitnessForm::kEqn3);
  for (FitnessTracker* t : {&per_step, &eqn3}) {
    t->Observe(far, 0);
    t->Observe(touching, 1);
  }
  EXPECT_DOUBLE_EQ(per_step.fitness(), 1.3) << "the per-step rule scores the touching step";
  EXPECT_DOUBLE_EQ(eqn3.fitness(), 1.9) << "eqn 3: 1 + the best D_back of any step";
  EXPECT_FALSE(eqn3.success()) << "a success is still one step with both tips and D_back > 0.825";
  FitnessTracker untouched(FitnessForm::kEqn3);
  untouched.Observe(far, 0);
  EXPECT_DOUBLE_EQ(untouched.fitness(), 0.25) << "without a touch, the best D_left * D_right";
}

TEST(Evaluate, AVariantIsSimulatedWithItsChoices) {
  ASSERT_TRUE(InitOde().ok());
  ModelParameters weak;
  weak.servo_gain = 0.5;
  auto lift = MakeScriptedController(ScriptedBehaviour::kLift, Morphology::kQuadruped, NeuronLayout::kStandard);
  const EvaluationResult plain = Simulate(RobotModelFor(Morphology::kQuadruped), NeuronLayout::kStandard, *lift, 0.0,
                                          400, 1, TouchRule::kTargetOnly);
  auto lift2 = MakeScriptedController(ScriptedBehaviour::kLift, Morphology::kQuadruped, NeuronLayout::kStandard);
  const EvaluationResult slow = Simulate(BuildRobotModel(Morphology::kQuadruped, weak), NeuronLayout::kStandard,
                                         *lift2, 0.0, 400, 1, TouchRule::kTargetOnly);
  EXPECT_TRUE(plain.success) << "the scripted lift succeeds on the default model";
  EXPECT_NE(plain.fitness, slow.fitness) << "a tenth of the servo gain changed nothing";
}

}  // namespace
}  // namespace chainlab
