// The `chainlab` executable: one program, one subcommand per task. Each subcommand lives beside the
// code it drives (worker/eval_command.h, master/campaign_commands.h, ...); this file only assembles
// them.
#include <CLI/CLI.hpp>

#include "master/campaign_commands.h"
#include "worker/eval_command.h"
#include "worker/model_command.h"
#include "worker/worker_command.h"

int main(int argc, char** argv) {
  CLI::App app{"chainlab: behaviour-chaining campaigns (Bongard 2008) on ODE"};
  app.require_subcommand(1);
  int exit_code = 0;
  chainlab::AddRunCommand(app, &exit_code);
  chainlab::AddMasterCommand(app, &exit_code);
  chainlab::AddWorkerCommand(app, &exit_code);
  chainlab::AddStatusCommand(app, &exit_code);
  chainlab::AddEvalCommand(app, &exit_code);
  chainlab::AddModelCommand(app, &exit_code);
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
