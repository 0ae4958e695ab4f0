// `chainlab keygen --out PATH/NAME [--force] [--owner USER[:GROUP]]`: a fresh CurveZMQ key pair,
// written as PATH/NAME.pub (the public key, to share: mode 0644) and PATH/NAME.key (public and secret
// key, to keep: mode 0600); formats in proto/curve_keys.h and docs/security.md. Refuses to replace
// either file without --force. With --owner both files are given to that user (and group), so that
// root can make the key of a service account that must read it (docs/security.md, "Who reads each
// key"); the owner is checked before anything is written. Prints the public key on stdout. Exit 0 on
// success, 2 on any error.

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli/commands.h"
#include "cli/fail.h"
#include "common/file_owner.h"
#include "proto/curve_keys.h"

namespace chainlab {

void AddKeygenCommand(CLI::App& app, int* exit_code) {
  struct Options {
    std::string out;
    bool force = false;
    std::string owner;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("keygen", "Write a CurveZMQ key pair: NAME.pub (share) and NAME.key (secret)");
  cmd->add_option("--out", o->out, "PATH/NAME: writes PATH/NAME.pub and PATH/NAME.key")->required();
  cmd->add_flag("--force", o->force, "Replace existing key files");
  cmd->add_option("--owner", o->owner,
                  "USER or USER:GROUP: give both files to the account that will read the key (as root; e.g. the "
                  "systemd units' chainlab; docs/security.md)");
  cmd->callback([o, exit_code] {
    auto fail = [&](const std::string& message) { *exit_code = Fail("keygen", message); };
    std::optional<FileOwner> owner;
    if (!o->owner.empty()) {
      auto parsed = ParseFileOwner(o->owner);
      if (!parsed.ok()) return fail("--owner: " + parsed.status().message());
      if (std::string problem = FileOwnerProblem(parsed.value()); !problem.empty()) return fail("--owner: " + problem);
      owner = parsed.value();
    }
    auto keys = GenerateKeyPair();
    if (!keys.ok()) return fail(keys.status().message());
    if (Status s = WriteKeyPairFiles(o->out, keys.value(), o->force); !s.ok()) return fail(s.message());
    if (owner) {
      for (const char* suffix : {".pub", ".key"}) {
        if (Status s = GiveFileTo(o->out + suffix, *owner); !s.ok()) {
          return fail(s.message() + " (both files were written, still this user's)");
        }
      }
    }
    std::cerr << "wrote " << o->out << ".pub (public: give it to the other side) and " << o->out
              << ".key (secret: keep it here" << (owner ? ", readable by " + owner->text + " only" : std::string())
              << ")\n";
    std::cout << keys.value().public_z85 << "\n";
    *exit_code = 0;
  });
}

}  // namespace chainlab
