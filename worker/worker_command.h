// `chainlab worker --connect tcp://HOST:PORT [-j N] [--null] [--curve-key FILE.key --server-public
// MASTER.pub]`: N evaluator processes (default: one per core) supervised by this one. With keys
// (both or neither; read once here, inherited by the forked evaluators) the connection is
// CurveZMQ-encrypted and the master is authenticated by its public key; a key error exits 2 at
// once, and a master that refuses the key ends every evaluator with exit 3. An evaluator that dies is restarted (with back-off if it keeps
// dying); SIGTERM or SIGINT is passed on to every evaluator, which finishes the evaluation in hand
// and leaves; then the supervisor exits.
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

void AddWorkerCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
