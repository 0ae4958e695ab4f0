// The `chainlab` executable: one program, one subcommand per task. Each subcommand lives beside the
// code it drives (worker/eval_command.h, master/campaign_commands.h, ...); this file only assembles
// them.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "master/analysis_commands.h"
#include "master/campaign_commands.h"
#include "master/keygen_command.h"
#include "worker/eval_command.h"
#include "worker/model_command.h"
#include "worker/worker_command.h"

int main(int argc, char** argv) {
  // Logs go to stderr, so that stdout holds only what a command prints (summaries, JSON, hashes).
  spdlog::set_default_logger(spdlog::stderr_logger_mt("chainlab"));
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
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
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}
