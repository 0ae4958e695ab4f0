// `chainlab run`: master and local workers in one command, on loopback (cli/campaign_session.h). A
// new database gets the demo campaign unless --config says otherwise; an existing one is resumed.
#include <unistd.h>

#include <memory>

#include "cli/campaign_session.h"
#include "cli/commands.h"

namespace chainlab {

void AddRunCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Run a campaign on this machine: master and local workers");
  AddCampaignOptions(cmd, *o, false);
  cmd->add_option("-j,--processes", o->processes, "Local evaluator processes (default: one per core)");
  cmd->callback([o, exit_code] {
    o->bind = "tcp://127.0.0.1:*";
    if (!o->config && access(o->db.c_str(), F_OK) != 0) o->config = "demo";  // a new database: the demo campaign
    *exit_code = RunCampaignSession("run", *o, true);
  });
}

}  // namespace chainlab
