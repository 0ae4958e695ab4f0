// `chainlab children --db F --run ID [--generation G] [--count N] [--out FILE.jsonl]`: what a run's
// hill climber is trying at a recorded state (analysis/plateau.py, issue 19). Re-evaluates the next N
// children the run draws from a parent (common/run_seeds.h: exactly the ones the run evaluates there
// while that parent stays), in that parent's environment, and measures in each child's trace what the
// body and the target do: whether and when both claw tips hold the target, how high the lift gets
// while they do, how far the target was pushed and how much it tipped, the body's tilt, how far the
// body walked before gripping. One JSON object per child into --out, a summary on stdout.
//
// Without --generation: the run's current parent in its current environment (the state a plateaued
// run is stuck in), children of generations g+1..g+N with the ODE seeds of its next evaluations.
// With --generation G: the parent it had after generation G, in the environment it was adopted in.
// With --forced-lift: each child that grips is simulated again, lifted as the scripted lift does from
// its first grip on ("forced_lift" in its JSON): could that grip have succeeded at all?
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/fail.h"
#include "common/run_seeds.h"
#include "store/campaign.h"
#include "store/replay.h"
#include "worker/evaluate.h"
#include "worker/model_description.h"
#include "worker/ode_runtime.h"
#include "worker/scripted.h"
#include "worker/sensors.h"
#include "worker/trace_measures.h"

namespace chainlab {
namespace {

struct ChildrenOptions {
  std::string db;
  int run = 0;
  std::optional<std::int64_t> generation;
  int count = 100;
  std::string out;
  bool forced_lift = false;
};

int Children(const ChildrenOptions& o) {
  if (Status ode = InitOde(); !ode.ok()) return Fail("children", ode.message());
  if (o.count < 1 || o.count > 100000) return Fail("children", "--count must be 1 to 100000");
  auto campaign = OpenExistingCampaign(o.db);
  if (!campaign.ok()) return Fail("children", campaign.status().message());
  OpenCampaign& c = campaign.value();
  if (Status s = RequireModel(c, ModelFingerprint(), o.db,
                              "its children would not be the campaign's (use the chainlab that ran it)");
      !s.ok()) {
    return Fail("children", s.message());
  }
  if (o.run < 0 || o.run >= static_cast<int>(c.runs.size())) {
    return Fail("children", "no run " + std::to_string(o.run) + ": the campaign has runs 0 to " +
                                std::to_string(c.runs.size() - 1));
  }
  const RunState& state = c.runs[static_cast<std::size_t>(o.run)];
  if (state.lineage_length == 0) return Fail("children", "run " + std::to_string(o.run) + " has no parent yet");
  const CampaignConfig variant = VariantConfig(c.config, state.variant);  // the run's rules, model and mutation
  EvaluationInput base;
  base.morphology = state.morphology;
  base.rules = variant.rules;
  base.model = variant.model;
  std::int64_t generation = state.generation;
  std::int64_t ordinal = state.evaluations;  // the ODE seeds of the run's next evaluations
  Genome parent = state.parent;
  base.target_distance = state.target_distance;
  base.steps = state.evaluation_steps;
  std::string what = "run " + std::to_string(o.run) + "'s current parent (generation " + std::to_string(generation) + ")";
  if (o.generation) {
    auto target = FindReplayTarget(*c.store, c.config, ReplaySelection{o.run, o.generation, std::nullopt});
    if (!target.ok()) return Fail("children", o.db + ": " + target.status().message());
    parent = target.value().input.genome;
    base.target_distance = target.value().input.target_distance;
    base.steps = target.value().input.steps;
    generation = *o.generation;
    ordinal = -1;  // not known without replaying the run: evaluation seeds from the generation
    what = target.value().description;
  }
  std::ofstream out;
  if (!o.out.empty()) {
    out.open(o.out);
    if (!out) return Fail("children", "cannot write '" + o.out + "'");
  }
  int successes = 0, grips = 0, early = 0, forced_successes = 0;
  double best = 0;
  for (int i = 1; i <= o.count; ++i) {
    EvaluationInput input = base;
    input.genome = ChildOfGeneration(c.config.seed, state.seed_key(), generation + i, parent, variant.rules.ranges,
                                     variant.expected_replacements)
                       .child;
    input.seed = EvaluationSeed(c.config.seed, state.seed_key(), ordinal >= 0 ? ordinal + i - 1 : generation + i);
    Trace trace;
    SimulationOptions sim;
    sim.trace = &trace;
    auto evaluated = Evaluate(input, sim);
    if (!evaluated.ok()) return Fail("children", evaluated.status().message());
    nlohmann::json j = MeasureTrace(trace, evaluated.value());
    j["generation"] = generation + i;
    if (o.forced_lift && j["grip_steps"].get<int>() > 0) {  // the same child, lifted once it grips
      CtrnnController network(input.genome, input.rules.integrator);
      std::unique_ptr<Controller> lift = MakeLiftOnceGripped(network, input.morphology, input.rules.layout);
      Trace forced;
      SimulationOptions forced_sim;
      forced_sim.trace = &forced;
      const RobotModel robot = BuildRobotModel(input.morphology, input.model);
      const EvaluationResult f = Simulate(robot, input.rules.layout, *lift, input.target_distance, input.steps,
                                          input.seed, input.rules.touch, forced_sim);
      const nlohmann::json m = MeasureTrace(forced, f);
      j["forced_lift"] = {{"success", f.success},
                          {"fitness", f.fitness},
                          {"max_back_gripping", m["max_back_gripping"]},
                          {"claw_at_max_back", m["claw_at_max_back"]},
                          {"body_tilt_at_max_back", m["body_tilt_at_max_back"]},
                          {"grip_steps", m["grip_steps"]}};
      forced_successes += f.success;
    }
    successes += evaluated.value().success;
    grips += j["grip_steps"].get<int>() > 0;
    early += evaluated.value().early_stopped;
    best = std::max(best, evaluated.value().fitness);
    if (out) out << j.dump() << "\n";
  }
  std::printf("chainlab children: %s, d = %.2f m, %d steps: %d children, %d succeed, %d grip the target, %d stop early, "
              "best fitness %.4f%s%s\n",
              what.c_str(), base.target_distance, base.steps, o.count, successes, grips, early, best,
              o.out.empty() ? "" : "; wrote ", o.out.c_str());
  if (o.forced_lift) std::printf("forced lift: %d of the %d that grip succeed\n", forced_successes, grips);
  if (out && !out.good()) return Fail("children", "error writing '" + o.out + "'");
  return 0;
}

}  // namespace

void AddChildrenCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<ChildrenOptions>();
  CLI::App* cmd = app.add_subcommand(
      "children", "Re-evaluate the next children a run draws from a recorded parent, and measure each (plateau.py)");
  cmd->add_option("--db", o->db, "The campaign database")->required();
  cmd->add_option("--run", o->run, "The run (run_id, 0-based)")->required();
  cmd->add_option("--generation", o->generation,
                  "The parent the run had after this generation, in the environment it was adopted in (default: "
                  "its current parent, in its current environment)");
  cmd->add_option("--count", o->count, "Children to evaluate")->capture_default_str();
  cmd->add_option("--out", o->out, "One JSON object per child into this file");
  cmd->add_flag("--forced-lift", o->forced_lift,
                "Also simulate each child that grips with the pincers closed and the claw base swung to the top "
                "of its range from its first grip on (worker/scripted.h, MakeLiftOnceGripped)");
  cmd->callback([o, exit_code] { *exit_code = Children(*o); });
}

}  // namespace chainlab
