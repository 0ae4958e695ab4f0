// `chainlab replay --db F --run ID [--generation G | --success SEQ] [--trace F.csv] [--frames DIR]
// [--frame-every N] [--json]`: re-evaluates one recorded controller of a campaign in the environment
// and with the ODE seed it was recorded with, says whether the fitness is reproduced exactly, and
// writes its trace (and frames, through analysis/render_robot.py).
//
// This is where the two sides meet, and the only place they do: store/replay.h finds what to
// replay in the database (no simulator there), worker/evaluate.h simulates it (no database there).
// The store's and the master's libraries stay free of ODE; the executable links both.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/analysis_scripts.h"
#include "cli/commands.h"
#include "cli/fail.h"
#include "store/campaign.h"
#include "store/replay.h"
#include "worker/evaluate.h"
#include "worker/model_description.h"
#include "worker/ode_runtime.h"

namespace chainlab {
namespace {

struct ReplayOptions {
  std::string db;
  int run = 0;
  std::optional<std::int64_t> generation;
  std::optional<int> success;
  std::string trace;
  std::string frames;
  int frame_every = 0;  // 0: about 100 frames over the evaluation
  bool json = false;
};

// Renders every `every`-th step of the trace as frame_NNNNN.png in `dir` (analysis/render_robot.py).
Status RenderFrames(const std::string& trace, const std::string& dir, int steps, int every) {
  auto script = FindAnalysisScript("render_robot.py");
  if (!script.ok()) return script.status();
  auto code = RunPythonScript(
      script.value(), {"--trace", trace, "--frames", dir, "--steps",
                       "0:" + std::to_string(steps) + ":" + std::to_string(every), "--chainlab", SelfExecutable()});
  if (!code.ok()) return code.status();
  if (code.value() != 0)
    return Status::Internal("render_robot.py failed (exit status " + std::to_string(code.value()) + ")");
  return Status::Ok();
}

int Replay(const ReplayOptions& o) {
  if (Status ode = InitOde(); !ode.ok()) return Fail("replay", ode.message());
  if (!o.frames.empty() && o.trace.empty())
    return Fail("replay", "--frames needs --trace FILE.csv (the frames are drawn from it)");
  if (o.frame_every < 0) return Fail("replay", "--frame-every must be >= 1 (or 0: about 100 frames)");
  auto campaign = OpenExistingCampaign(o.db);
  if (!campaign.ok()) return Fail("replay", campaign.status());
  OpenCampaign& c = campaign.value();
  // Another robot model would not reproduce what the campaign recorded: refuse, as the master does.
  if (Status s = RequireModel(c, ModelFingerprint(), o.db,
                              "its replays would not reproduce the campaign (use the chainlab that ran it)");
      !s.ok()) {
    return Fail("replay", s.message());
  }
  auto target = FindReplayTarget(*c.store, c.config, ReplaySelection{o.run, o.generation, o.success});
  if (!target.ok()) return Fail("replay", o.db + ": " + target.status().message());
  const ReplayTarget& t = target.value();

  Trace trace;
  SimulationOptions sim;
  if (!o.trace.empty()) sim.trace = &trace;
  auto evaluated = Evaluate(t.input, sim);
  if (!evaluated.ok()) return Fail("replay", evaluated.status().message());
  const EvaluationResult& r = evaluated.value();
  if (sim.trace) {
    if (Status s = WriteTraceCsv(trace, o.trace); !s.ok()) return Fail("replay", s.message());
  }
  const bool reproduced = r.fitness == t.recorded_fitness;
  if (o.json) {
    nlohmann::json j = {
        {"run", o.run},
        {"controller", t.description},
        {"morphology", std::string(MorphologyName(t.input.morphology))},
        {"target_distance", t.input.target_distance},
        {"steps_requested", t.input.steps},
        {"ode_seed", t.input.seed},
        {"exact_seed", t.exact_seed},
        {"fitness", r.fitness},
        {"recorded_fitness", t.recorded_fitness},
        {"reproduced", reproduced},
        {"success", r.success},
        {"first_success_step", r.first_success_step},
        {"steps", r.steps_simulated},
        {"early_stopped", r.early_stopped},
        {"exploded", r.exploded},
        {"displacement", r.displacement},
        {"trace", o.trace},
    };
    std::cout << j.dump() << "\n";
  } else {
    std::printf("chainlab replay: %s\n", t.description.c_str());
    std::printf("  %s, d = %.2f m, %d steps, ODE seed %llu%s\n",
                std::string(MorphologyName(t.input.morphology)).c_str(), t.input.target_distance, t.input.steps,
                static_cast<unsigned long long>(t.input.seed),
                t.exact_seed ? "" : " (row from schema 1: evaluation 0's seed)");
    std::printf("  fitness       %.6f (recorded %.6f: %s)\n", r.fitness, t.recorded_fitness,
                reproduced ? "reproduced exactly" : "DIFFERS");
    if (r.success) std::printf("  success       yes (first at step %d)\n", r.first_success_step);
    else std::printf("  success       no\n");
    std::printf("  steps         %d of %d%s\n", r.steps_simulated, t.input.steps,
                r.early_stopped ? " (stopped early)" : "");
    if (!o.trace.empty()) std::printf("  trace         %s\n", o.trace.c_str());
  }
  if (!reproduced) {
    std::cerr << "chainlab replay: warning: the re-evaluation's fitness " << r.fitness << " differs from the recorded "
              << t.recorded_fitness << " (another chainlab build or ODE version than the campaign's?)\n";
  }
  if (!o.frames.empty()) {
    const int every = o.frame_every > 0 ? o.frame_every : std::max(1, r.steps_simulated / 100);
    if (Status s = RenderFrames(o.trace, o.frames, r.steps_simulated, every); !s.ok())
      return Fail("replay", s.message());
    std::fprintf(o.json ? stderr : stdout, "  frames        %s (every %d steps)\n", o.frames.c_str(), every);
  }
  return 0;
}

}  // namespace

void AddReplayCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand("replay", "Re-evaluate one recorded controller of a campaign (and trace it)");
  cmd->add_option("--db", o->db, "The campaign database")->required();
  cmd->add_option("--run", o->run, "The run (run_id, 0-based)")->required();
  auto* generation =
      cmd->add_option("--generation", o->generation,
                      "The parent the run had after this generation, in the environment it was adopted in "
                      "(default: its current parent)");
  cmd->add_option("--success", o->success, "Success number SEQ of the run instead (0-based; -1: the last)")
      ->excludes(generation);
  cmd->add_option("--trace", o->trace, "Write the per-step trace to this CSV file");
  cmd->add_option("--frames", o->frames, "Also render frames (frame_NNNNN.png) of the trace into this folder");
  cmd->add_option("--frame-every", o->frame_every, "Render every N-th step (default: about 100 frames)");
  cmd->add_flag("--json", o->json, "Print one JSON object instead of a summary");
  cmd->callback([o, exit_code] { *exit_code = Replay(*o); });
}

}  // namespace chainlab
