// `chainlab keygen --out PATH/NAME [--force]`: a fresh CurveZMQ key pair, written as PATH/NAME.pub
// (the public key, to share: mode 0644) and PATH/NAME.key (public and secret key, to keep: mode
// 0600); formats in proto/curve_keys.h and docs/security.md. Refuses to replace either file
// without --force. Prints the public key on stdout. Exit 0 on success, 2 on any error.
#pragma once

#include <CLI/CLI.hpp>

namespace chainlab {

void AddKeygenCommand(CLI::App& app, int* exit_code);

}  // namespace chainlab
