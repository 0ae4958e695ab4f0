// The campaign subcommands: `chainlab master` (the master alone, for workers on other machines),
// `chainlab run` (master and local workers in one command), `chainlab status` (the summary of any
// campaign database, running or not; `--lineage-hash` prints the determinism hash).
//
// `chainlab master` is secure by default (docs/security.md): with `--curve-secret FILE.key
// --allow PATH` (both or neither) its traffic is CurveZMQ-encrypted and only workers whose public
// key is on the allow-list get in, on any address; without keys it binds only loopback (or
// ipc/inproc) unless --insecure is given. Key or list errors exit 2 before any database is touched.
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

void AddMasterCommand(CLI::App& app, int* exit_code);
void AddRunCommand(CLI::App& app, int* exit_code);
void AddStatusCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
