// `chainlab eval`: one controller (a genome file, a random genome, or the scripted lift, walk or Fig. 1
// manoeuvre)
// in the simulated world, printed as a summary or one JSON object (README: every flag and key).
// Bad input exits 2 with a message naming the problem.

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/fail.h"
#include "common/genome.h"
#include "campaign/open_choices.h"
#include "store/campaign.h"
#include "worker/evaluate.h"
#include "worker/model_description.h"
#include "worker/ode_runtime.h"
#include "worker/scripted.h"
#include "worker/scripted_fig1.h"
#include "worker/trace_measures.h"

namespace chainlab {
namespace {

struct EvalOptions {
  std::string genome_file;
  std::optional<std::uint64_t> random_seed;
  std::string scripted;
  std::string morphology = "quadruped";
  std::string layout = "standard";
  std::string integrator = "rk4";
  std::string touch = "target";
  bool wide_bias = false;
  double distance = 0.0;
  std::optional<int> steps;
  std::uint64_t ode_seed = 0;
  bool json = false;
  std::string trace_file;
  std::string write_genome;
  std::string db;                 // with `variant`: take a campaign variant's open choices
  std::string variant;
  std::vector<std::string> sets;  // NAME=VALUE: an open choice (campaign/open_choices.h)
  std::vector<std::string> probe;  // NAME=VALUE: a parameter of the Fig. 1 probe (worker/scripted_fig1.h)
};

// The model's open choices for this evaluation: the defaults, a campaign variant's (--db, --variant),
// then each --set NAME=VALUE of a model.* choice on top. Errors name the variant or the key.
Result<ModelParameters> ChosenModel(const EvalOptions& o) {
  CampaignConfig chosen;
  if (!o.variant.empty() || !o.db.empty()) {
    if (o.variant.empty() || o.db.empty()) return Status::InvalidArgument("--variant and --db go together");
    auto campaign = OpenExistingCampaign(o.db);
    if (!campaign.ok()) return campaign.status();
    const CampaignConfig& c = campaign.value().config;
    int found = -1;
    for (int v = 0; v < c.variant_count(); ++v) {
      if (VariantName(c, v) == o.variant) found = v;
    }
    if (found < 0) {
      std::string names;
      for (int v = 0; v < c.variant_count(); ++v) names += (v ? ", " : "") + VariantName(c, v);
      return Status::InvalidArgument("campaign '" + c.name + "' in " + o.db + " has no variant '" + o.variant +
                                     "' (it has: " + names + ")");
    }
    chosen = VariantConfig(c, found);
  }
  for (const std::string& set : o.sets) {
    if (Status s = ApplyModelSetting(chosen, set); !s.ok()) return s;
  }
  return chosen.model;
}

int FailEval(const std::string& message) { return Fail("eval", message); }

void PrintHuman(const std::string& what, const EvalOptions& o, int steps, std::size_t genome_size,
                const EvaluationResult& r) {
  std::printf("chainlab eval: %s, %s, d = %.2f m, %d steps\n", o.morphology.c_str(), what.c_str(), o.distance, steps);
  std::printf("  fitness       %.6f\n", r.fitness);
  if (r.success) {
    std::printf("  success       yes (first at step %d, t = %.3f s)\n", r.first_success_step,
                r.first_success_step * 0.005);
  } else {
    std::printf("  success       no\n");
  }
  std::printf("  steps         %d of %d%s\n", r.steps_simulated, steps,
              r.early_stopped ? " (stopped early: the robot stopped moving)" : "");
  std::printf("  exploded      %s\n", r.exploded ? ("yes: " + r.explosion).c_str() : "no");
  std::printf("  displacement  %.4f m forward\n", r.displacement);
  std::printf("  genome size   %zu\n", genome_size);
  std::printf("  cpu           %.4f s (%.1f us per step)\n", r.cpu_seconds,
              r.steps_simulated ? 1e6 * r.cpu_seconds / r.steps_simulated : 0.0);
  if (r.ode_messages) std::printf("  ode messages  %d\n", r.ode_messages);
}

int Run(const EvalOptions& o) {
  if (Status ode = InitOde(); !ode.ok()) return FailEval(ode.message());
  const int sources = !o.genome_file.empty() + o.random_seed.has_value() + !o.scripted.empty();
  if (sources != 1) return FailEval("give exactly one of --genome FILE, --seed N, --scripted lift|walk|fig1");
  if (!o.probe.empty() && o.scripted != "fig1") return FailEval("--probe goes with --scripted fig1");

  auto morphology = ParseMorphology(o.morphology);
  if (!morphology.ok()) return FailEval(morphology.status().message());
  auto layout = ParseNeuronLayout(o.layout);
  if (!layout.ok()) return FailEval(layout.status().message());
  auto integrator = ParseIntegrator(o.integrator);
  if (!integrator.ok()) return FailEval(integrator.status().message());
  auto touch = ParseTouchRule(o.touch);
  if (!touch.ok()) return FailEval(touch.status().message());

  EvaluationInput input;
  input.morphology = morphology.value();
  input.target_distance = o.distance;
  input.seed = o.ode_seed;
  input.rules.layout = layout.value();
  input.rules.integrator = integrator.value();
  input.rules.touch = touch.value();
  input.rules.ranges = o.wide_bias ? WideBiasRanges() : PaperRanges();
  auto model = ChosenModel(o);
  if (!model.ok()) return FailEval(model.status().message());
  input.model = model.value();
  const GenomeShape shape = GenomeShape::For(input.morphology, input.rules.layout);

  Trace trace;
  SimulationOptions sim;
  if (!o.trace_file.empty()) sim.trace = &trace;

  std::string what;
  EvaluationResult result;
  int steps = 0;
  nlohmann::json probe;  // --scripted fig1: its parameters, where it stopped, and the trace's measures
  if (!o.scripted.empty()) {
    // The Fig. 1 probe (its parameters, where it stopped, the trace's measures), or lift or walk.
    const bool fig1 = o.scripted == "fig1";
    Fig1Parameters parameters;
    std::unique_ptr<Controller> controller;
    Fig1Controller* probe_controller = nullptr;
    if (fig1) {
      for (const std::string& p : o.probe) {
        if (Status s = SetFig1Parameter(parameters, p); !s.ok()) return FailEval(s.message());
      }
      auto made = std::make_unique<Fig1Controller>(input.morphology, input.rules.layout, parameters);
      probe_controller = made.get();
      controller = std::move(made);
      steps = o.steps.value_or(kFig1DefaultSteps);
    } else {
      auto behaviour = ParseScriptedBehaviour(o.scripted);
      if (!behaviour.ok()) {
        return FailEval("unknown scripted controller '" + o.scripted + "' (expected lift, walk or fig1)");
      }
      controller = MakeScriptedController(behaviour.value(), input.morphology, input.rules.layout);
      steps = o.steps.value_or(DefaultScriptedSteps(behaviour.value()));
    }
    if (steps < 1) return FailEval("--steps must be >= 1, got " + std::to_string(steps));
    if (!std::isfinite(o.distance) || o.distance < 0) return FailEval("--distance must be >= 0");
    what = "scripted " + o.scripted;
    if (fig1) sim.trace = &trace;  // the probe measures its trace, asked for (--trace) or not
    const RobotModel robot = BuildRobotModel(input.morphology, input.model);
    result = Simulate(robot, input.rules.layout, *controller, o.distance, steps, o.ode_seed, input.rules.touch, sim);
    if (fig1) {
      probe = {{"parameters", DescribeFig1Parameters(parameters)},
               {"stop_step", probe_controller->stop_step()},
               {"final_phase", std::string(Fig1PhaseName(probe_controller->phase()))},
               {"measures", MeasureTrace(*sim.trace, result)}};
    }
  } else {
    if (o.random_seed) {
      Rng rng(*o.random_seed);
      input.genome = RandomGenome(shape, input.rules.ranges, rng);
      what = "random genome (seed " + std::to_string(*o.random_seed) + ")";
    } else {
      auto genome = ReadGenomeFile(o.genome_file, shape);
      if (!genome.ok()) return FailEval(genome.status().message());
      input.genome = std::move(genome).value();
      what = "genome " + o.genome_file;
    }
    if (!o.write_genome.empty()) {
      std::FILE* f = std::fopen(o.write_genome.c_str(), "w");
      if (f == nullptr) return FailEval("cannot write genome file '" + o.write_genome + "'");
      const std::string text = FormatGenome(input.genome, what);
      std::fputs(text.c_str(), f);
      std::fclose(f);
    }
    steps = o.steps.value_or(100);
    input.steps = steps;
    auto evaluated = Evaluate(input, sim);
    if (!evaluated.ok()) return FailEval(evaluated.status().message());
    result = evaluated.value();
  }

  if (!o.trace_file.empty()) {
    if (Status written = WriteTraceCsv(trace, o.trace_file); !written.ok()) {
      std::cerr << "chainlab eval: error: " << written.message() << "\n";
      return 1;
    }
  }
  if (o.json) {
    nlohmann::json j = {
        {"morphology", o.morphology},
        {"controller", what},
        {"target_distance", o.distance},
        {"steps_requested", steps},
        {"fitness", result.fitness},
        {"success", result.success},
        {"first_success_step", result.first_success_step},
        {"steps", result.steps_simulated},
        {"early_stopped", result.early_stopped},
        {"exploded", result.exploded},
        {"explosion", result.explosion},
        {"displacement", result.displacement},
        {"genome_size", shape.size()},
        {"cpu_seconds", result.cpu_seconds},
        {"ode_messages", result.ode_messages},
        {"model_fingerprint", ModelFingerprint(input.model)},
    };
    if (!probe.is_null()) j["probe"] = probe;
    std::cout << j.dump() << "\n";
  } else {
    PrintHuman(what, o, steps, shape.size(), result);
    if (!probe.is_null()) {
      const nlohmann::json& m = probe["measures"];
      std::printf("  probe         %s\n", probe["parameters"].get<std::string>().c_str());
      std::printf("  walk stopped  at step %d (phase at the end: %s)\n", probe["stop_step"].get<int>(),
                  probe["final_phase"].get<std::string>().c_str());
      std::printf("  first grip    step %d, target tilt before it %.1f deg, moved %.3f m\n",
                  m["first_grip_step"].get<int>(), m["target_tilt_before_grip"].get<double>(),
                  m["target_moved_before_grip"].get<double>());
      std::printf("  lift          max D_back while gripping %.4f (margin %+.4f)\n",
                  m["max_back_gripping"].get<double>(), m["max_back_gripping"].get<double>() - kSuccessBackDistance);
    }
  }
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<EvalOptions>();
  CLI::App* eval = app.add_subcommand("eval", "Evaluate one controller in the simulated world");
  eval->add_option("--genome", options->genome_file, "Genome file (docs/genome-format.md)");
  eval->add_option("--seed", options->random_seed, "Evaluate a random genome drawn with this seed");
  eval->add_option("--scripted", options->scripted, "Scripted controller: lift, walk or fig1 (the Fig. 1 probe)");
  eval->add_option("--probe", options->probe, "NAME=VALUE: a parameter of the fig1 probe (repeatable)");
  eval->add_option("--morphology", options->morphology, "quadruped or hexapod")->capture_default_str();
  eval->add_option("--layout", options->layout, "Neuron layout: standard (11/15) or compact (10/14)")
      ->capture_default_str();
  eval->add_option("--integrator", options->integrator, "CTRNN integrator: rk4 or euler")->capture_default_str();
  eval->add_option("--touch", options->touch, "What touch sensors feel: target or any")->capture_default_str();
  eval->add_flag("--wide-bias", options->wide_bias, "Biases theta in [-4, 4] (original code) instead of [-1, 1]");
  eval->add_option("--distance", options->distance, "Target distance d, m")->capture_default_str();
  eval->add_option("--steps", options->steps,
                   "Evaluation steps (default: 100 for a genome, 400 for lift, 4000 for walk)");
  eval->add_option("--ode-seed", options->ode_seed, "Seed of ODE's own generator")->capture_default_str();
  eval->add_flag("--json", options->json, "Print one JSON object instead of a summary");
  eval->add_option("--trace", options->trace_file, "Write a per-step trace to this CSV file");
  eval->add_option("--write-genome", options->write_genome, "Also write the evaluated genome to this file");
  eval->add_option("--set", options->sets,
                   "NAME=VALUE: an open choice of the model (model.*, docs/config.md \"Variants\"), repeatable");
  eval->add_option("--db", options->db, "With --variant: the campaign whose variant's open choices to take");
  eval->add_option("--variant", options->variant, "With --db: the campaign variant (its name) to evaluate under");
  eval->callback([options, exit_code] { *exit_code = Run(*options); });
}

}  // namespace chainlab
