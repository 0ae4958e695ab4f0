// `chainlab worker --connect tcp://HOST:PORT [-j N] [--null]`: N evaluator processes (default: one
// per core) supervised by this one. An evaluator that dies is restarted (with back-off if it keeps
// dying); SIGTERM or SIGINT is passed on to every evaluator, which finishes the evaluation in hand
// and leaves; then the supervisor exits.
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

void AddWorkerCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
