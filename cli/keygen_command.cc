// `chainlab keygen --out PATH/NAME [--force]`: a fresh CurveZMQ key pair, written as PATH/NAME.pub
// (the public key, to share: mode 0644) and PATH/NAME.key (public and secret key, to keep: mode
// 0600); formats in proto/curve_keys.h and docs/security.md. Refuses to replace either file
// without --force. Prints the public key on stdout. Exit 0 on success, 2 on any error.

#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/fail.h"
#include "proto/curve_keys.h"

namespace chainlab {

void AddKeygenCommand(CLI::App& app, int* exit_code) {
  struct Options {
    std::string out;
    bool force = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("keygen", "Write a CurveZMQ key pair: NAME.pub (share) and NAME.key (secret)");
  cmd->add_option("--out", o->out, "PATH/NAME: writes PATH/NAME.pub and PATH/NAME.key")->required();
  cmd->add_flag("--force", o->force, "Replace existing key files");
  cmd->callback([o, exit_code] {
    auto fail = [&](const std::string& message) { *exit_code = Fail("keygen", message); };
    auto keys = GenerateKeyPair();
    if (!keys.ok()) return fail(keys.status().message());
    if (Status s = WriteKeyPairFiles(o->out, keys.value(), o->force); !s.ok()) return fail(s.message());
    std::cerr << "wrote " << o->out << ".pub (public: give it to the other side) and " << o->out
              << ".key (secret: keep it here)\n";
    std::cout << keys.value().public_z85 << "\n";
    *exit_code = 0;
  });
}

}  // namespace chainlab
