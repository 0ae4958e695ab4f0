// What the master's unit tests share: a campaign of quadruped runs at d = 0 made from a few
// settings, and evaluation results made up without a simulation.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "campaign/campaign_config.h"
#include "common/evaluation.h"

namespace chainlab::testing {

struct OneTrial {
  std::string name = "test";
  int seed = 1;
  int runs = 1;                // runs_per_trial (one regime: quadruped; one trial: d = 0)
  std::string unit = "steps";  // the budget's unit
  double budget = 1e12;        // per run
  std::string scaffold;        // the [scaffold] table's lines, if any (e.g. "failure_generations = 5")
};

// The campaign `c` describes; a test failure (and a default config) if it does not parse.
inline CampaignConfig OneTrialCampaign(const OneTrial& c) {
  std::string toml =
      "[campaign]\nname = \"" + c.name + "\"\nseed = " + std::to_string(c.seed) +
      "\nregimes = [\"quadruped\"]\ninitial_distances = [0.0]\nruns_per_trial = " + std::to_string(c.runs) +
      "\n[budget]\nunit = \"" + c.unit + "\"\nper_run = " + std::to_string(c.budget) + "\n";
  if (!c.scaffold.empty()) toml += "[scaffold]\n" + c.scaffold + "\n";
  auto config = ParseCampaignConfig(toml, c.name);
  EXPECT_TRUE(config.ok()) << config.status().message();
  return config.ok() ? config.value() : CampaignConfig{};
}

// A result of this fitness after `steps` simulated steps and `cpu` CPU seconds; a success first
// reached at half its steps.
inline EvaluationResult Outcome(double fitness, bool success = false, int steps = 100, double cpu = 0.0) {
  EvaluationResult r;
  r.fitness = fitness;
  r.success = success;
  r.first_success_step = success ? steps / 2 : -1;
  r.steps_simulated = steps;
  r.cpu_seconds = cpu;
  return r;
}

}  // namespace chainlab::testing
