// The analysis subcommands: `chainlab replay` (re-evaluate one recorded controller of a campaign,
// with its trace and optionally rendered frames) and `chainlab report` (the paper's figures and
// tables from a campaign database: a thin wrapper over analysis/report.py).
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

void AddReplayCommand(CLI::App& app, int* exit_code);
void AddReportCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
