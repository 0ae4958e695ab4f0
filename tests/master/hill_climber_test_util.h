// What the hill climber's tests share: a small campaign config and synthetic evaluation results.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "common/evaluation.h"
#include "master/campaign_config.h"

namespace chainlab::hill_climber_testing {

// A small campaign: one regime (quadruped), one trial at d = 0, a large steps budget, and a scaffold
// that fails after 3 generations.
inline std::string SmallToml(int runs_per_trial = 1, double budget = 1e12, int failure_generations = 3,
                             const char* unit = "steps") {
  return R"(
[campaign]
name = "hill"
seed = 42
regimes = ["quadruped"]
initial_distances = [0.0]
runs_per_trial = )" +
         std::to_string(runs_per_trial) + R"(
[budget]
unit = ")" +
         unit + R"("
per_run = )" +
         std::to_string(budget) + R"(
[scaffold]
initial_steps = 100
harden_distance = 0.01
ease_steps = 10
failure_generations = )" +
         std::to_string(failure_generations) + "\n";
}

inline CampaignConfig SmallConfig(int runs_per_trial = 1, double budget = 1e12, int failure_generations = 3,
                                  const char* unit = "steps") {
  auto config = ParseCampaignConfig(SmallToml(runs_per_trial, budget, failure_generations, unit), "small");
  EXPECT_TRUE(config.ok()) << config.status().message();
  return config.ok() ? config.value() : CampaignConfig{};
}

inline EvaluationResult Outcome(double fitness, bool success = false, int steps = 100, double cpu = 0.0) {
  EvaluationResult r;
  r.fitness = fitness;
  r.success = success;
  r.first_success_step = success ? steps / 2 : -1;
  r.steps_simulated = steps;
  r.cpu_seconds = cpu;
  return r;
}

}  // namespace chainlab::hill_climber_testing
