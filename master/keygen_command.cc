#include "master/keygen_command.h"

#include <iostream>
#include <memory>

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
    auto fail = [&](const std::string& message) {
      std::cerr << "chainlab keygen: error: " << message << "\n";
      *exit_code = 2;
    };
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
