// The `chainlab` executable: one program, one subcommand per task (cli/commands.h).
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "cli/commands.h"
#include "cli/version_text.h"
#include "common/exit_codes.h"
#include "common/logging.h"
#include "common/numerics_pin.h"
#include "worker/numerics_fingerprint.h"

int main(int argc, char** argv) {
  // First: this may re-execute the program with glibc's libm choice pinned (common/numerics_pin.h).
  const chainlab::Status pinned = chainlab::PinNumerics(argv);
  chainlab::InitLogging();
  if (!pinned.ok()) spdlog::warn("{}", pinned.message());
  CLI::App app{"chainlab: behaviour-chaining campaigns (Bongard 2008) on ODE"};
  app.set_version_flag("--version", [] {
        std::string text = chainlab::VersionText(chainlab::NumericsFingerprint());
        text.pop_back();  // CLI11 ends the line itself
        return text;
      },
                       "Print the version, the fingerprints and the numerics of this machine");
  app.require_subcommand(1);
  int exit_code = 0;
  chainlab::AddCreateCommand(app, &exit_code);
  chainlab::AddRunCommand(app, &exit_code);
  chainlab::AddMasterCommand(app, &exit_code);
  chainlab::AddWorkerCommand(app, &exit_code);
  chainlab::AddStatusCommand(app, &exit_code);
  chainlab::AddBackupCommand(app, &exit_code);
  chainlab::AddExportCommand(app, &exit_code);
  chainlab::AddGrowCommand(app, &exit_code);
  chainlab::AddForgiveCommand(app, &exit_code);
  chainlab::AddEvalCommand(app, &exit_code);
  chainlab::AddModelCommand(app, &exit_code);
  chainlab::AddReplayCommand(app, &exit_code);
  chainlab::AddChildrenCommand(app, &exit_code);
  chainlab::AddReportCommand(app, &exit_code);
  chainlab::AddKeygenCommand(app, &exit_code);
  chainlab::AddDashboardCommand(app, &exit_code);
  chainlab::AddCostCommand(app, &exit_code);
  // CLI11's own exit codes (106 for a missing flag, 109 for an unknown one, ...) never leave: every
  // parse error is a refusal before anything was written (common/exit_codes.h).
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? chainlab::kExitOk : chainlab::kExitUsage;  // --help and --version are 0
  } catch (const std::exception& e) {
    spdlog::error("chainlab: internal error: {}", e.what());
    return chainlab::kExitFailed;
  }
  return exit_code;
}
