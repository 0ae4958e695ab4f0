// The `chainlab` executable: one program, one subcommand per task (cli/commands.h).
#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "common/logging.h"

int main(int argc, char** argv) {
  chainlab::InitLogging();
  CLI::App app{"chainlab: behaviour-chaining campaigns (Bongard 2008) on ODE"};
  app.require_subcommand(1);
  int exit_code = 0;
  chainlab::AddRunCommand(app, &exit_code);
  chainlab::AddMasterCommand(app, &exit_code);
  chainlab::AddWorkerCommand(app, &exit_code);
  chainlab::AddStatusCommand(app, &exit_code);
  chainlab::AddEvalCommand(app, &exit_code);
  chainlab::AddModelCommand(app, &exit_code);
  chainlab::AddReplayCommand(app, &exit_code);
  chainlab::AddReportCommand(app, &exit_code);
  chainlab::AddKeygenCommand(app, &exit_code);
  chainlab::AddDashboardCommand(app, &exit_code);
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
