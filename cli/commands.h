// The subcommands of the `chainlab` executable, one file each in cli/ on top of the libraries:
//   create, run, master (campaigns: store/, master/), status, backup, export, grow and forgive (store/), worker (worker/supervisor.h), eval, model (the
//   simulation: worker/), replay, children (the plateau analysis), report (analysis), keygen (proto/curve_keys.h), dashboard
//   (dashboard/), cost (this machine's speed and a campaign's CPU hours).
// Each Add*Command registers its subcommand on `app`; when it runs, it sets *exit_code to one of
// common/exit_codes.h (the table every command follows; docs/exit-codes.md).
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

void AddRunCommand(CLI::App& app, int* exit_code);
void AddCreateCommand(CLI::App& app, int* exit_code);
void AddMasterCommand(CLI::App& app, int* exit_code);
void AddStatusCommand(CLI::App& app, int* exit_code);
void AddBackupCommand(CLI::App& app, int* exit_code);
void AddExportCommand(CLI::App& app, int* exit_code);
void AddGrowCommand(CLI::App& app, int* exit_code);
void AddForgiveCommand(CLI::App& app, int* exit_code);
void AddWorkerCommand(CLI::App& app, int* exit_code);
void AddEvalCommand(CLI::App& app, int* exit_code);
void AddModelCommand(CLI::App& app, int* exit_code);
void AddReplayCommand(CLI::App& app, int* exit_code);
void AddChildrenCommand(CLI::App& app, int* exit_code);
void AddReportCommand(CLI::App& app, int* exit_code);
void AddKeygenCommand(CLI::App& app, int* exit_code);
void AddDashboardCommand(CLI::App& app, int* exit_code);
void AddCostCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
