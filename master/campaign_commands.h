// The campaign subcommands: `chainlab master` (the master alone, for workers on other machines),
// `chainlab run` (master and local workers in one command), `chainlab status` (the summary of any
// campaign database, running or not; `--lineage-hash` prints the determinism hash).
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

void AddMasterCommand(CLI::App& app, int* exit_code);
void AddRunCommand(CLI::App& app, int* exit_code);
void AddStatusCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
