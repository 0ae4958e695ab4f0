// The scripted Fig. 1 manoeuvre (worker/scripted_fig1.h, issue 28): with one parameter set it walks
// to the target, stops on its tip sensors, grips the standing target and lifts it past the back
// sensor's threshold at the paper's Fig. 1 distance; its parameters are refused by name when bad.
#include "worker/scripted_fig1.h"

#include <gtest/gtest.h>

#include "worker/evaluate.h"
#include "worker/ode_runtime.h"
#include "worker/trace_measures.h"

namespace chainlab {
namespace {

struct Probed {
  EvaluationResult result;
  nlohmann::json measures;
  int stop_step;
  Fig1Phase phase;
};

Probed Probe(const Fig1Parameters& p, double d, int steps) {
  Fig1Controller controller(Morphology::kQuadruped, NeuronLayout::kStandard, p);
  Trace trace;
  SimulationOptions options;
  options.trace = &trace;
  const EvaluationResult r = Simulate(Morphology::kQuadruped, NeuronLayout::kStandard, controller, d, steps, 0,
                                      TouchRule::kTargetOnly, options);
  return {r, MeasureTrace(trace, r), controller.stop_step(), controller.phase()};
}

// The parameter set of docs/results.md's probe that succeeds at 2.8 m in today's model.
Fig1Parameters Working() {
  Fig1Parameters p;
  p.near = 0.62;
  p.lower_steps = 300;
  return p;
}

TEST(Fig1Probe, WalksStopsGripsTheStandingTargetAndLiftsItAtTwoPointEightMetres) {
  ASSERT_TRUE(InitOde().ok());
  const Probed p = Probe(Working(), 2.8, 3000);
  EXPECT_TRUE(p.result.success);
  EXPECT_EQ(p.phase, Fig1Phase::kSwing);
  // It walked most of the way before the tips said near, and gripped after it stopped.
  EXPECT_GT(p.stop_step, 400);
  EXPECT_GT(p.measures["first_grip_step"].get<int>(), p.stop_step);
  EXPECT_GT(p.measures["walked_before_grip"].get<double>(), 2.0);
  // The target was standing when gripped, and the lift cleared the threshold.
  EXPECT_LT(p.measures["target_tilt_before_grip"].get<double>(), 5.0);
  EXPECT_GT(p.measures["max_back_gripping"].get<double>(), kSuccessBackDistance);
}

TEST(Fig1Probe, ATargetOutOfSensorRangeIsNeverReachedAndNeverGripped) {
  ASSERT_TRUE(InitOde().ok());
  // At 20 m the tips read 0 for the whole short evaluation: the probe keeps walking.
  const Probed p = Probe(Working(), 20.0, 600);
  EXPECT_FALSE(p.result.success);
  EXPECT_EQ(p.stop_step, -1);
  EXPECT_EQ(p.phase, Fig1Phase::kWalk);
  EXPECT_EQ(p.measures["first_grip_step"].get<int>(), -1);
  EXPECT_GT(p.result.displacement, 0.3);
}

TEST(Fig1Probe, LoweringTheClawFastLosesTheLift) {
  // The measured reason for lower_steps: eased down over 0.5 s the claw grips the standing target at
  // d = 0 but the lift stays below the threshold; over 1.5 s it passes (docs/results.md).
  ASSERT_TRUE(InitOde().ok());
  Fig1Parameters fast = Working();
  fast.gait_amplitude = 0;
  fast.lower_steps = 100;
  Fig1Parameters slow = fast;
  slow.lower_steps = 300;
  const Probed f = Probe(fast, 0.0, 3000), s = Probe(slow, 0.0, 3000);
  EXPECT_GE(f.measures["first_grip_step"].get<int>(), 0);
  EXPECT_FALSE(f.result.success);
  EXPECT_TRUE(s.result.success);
}

TEST(Fig1Parameters, SetsEachByNameAndRefusesBadOnesNamingThem) {
  Fig1Parameters p;
  ASSERT_TRUE(SetFig1Parameter(p, "near=0.7").ok());
  EXPECT_DOUBLE_EQ(p.near, 0.7);
  ASSERT_TRUE(SetFig1Parameter(p, "lower_steps=250").ok());
  EXPECT_EQ(p.lower_steps, 250);
  EXPECT_NE(DescribeFig1Parameters(p).find("near=0.7,settle_steps=40,lower_steps=250"), std::string::npos);
  for (const char* bad : {"nearly=1", "near", "near=x", "near=1.5", "gait_hz=0", "lower_steps=2.5",
                          "lower_steps=-1", "steer=-1"}) {
    const Status s = SetFig1Parameter(p, bad);
    ASSERT_FALSE(s.ok()) << bad;
    const std::string name = std::string(bad).substr(0, std::string(bad).find('='));
    EXPECT_NE(s.message().find(name), std::string::npos) << s.message();
  }
  EXPECT_NE(SetFig1Parameter(p, "nearly=1").message().find("settle_steps"), std::string::npos)
      << "an unknown name lists the known ones";
}

}  // namespace
}  // namespace chainlab
