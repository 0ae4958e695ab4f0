// `chainlab eval`: evaluate one controller (a genome file, a random genome, or a scripted
// behaviour) and print the result, as a human summary or as one JSON object.
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

// Adds the `eval` subcommand to `app`. Its callback runs the evaluation and sets *exit_code:
// 0 on success, 2 on bad input (the error is printed on stderr naming what is wrong), 1 if the
// trace cannot be written.
void AddEvalCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
