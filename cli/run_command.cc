// `chainlab run`: master and local workers in one command, on loopback (cli/campaign_session.h).
// --config creates the campaign when the database is missing (and must describe it when it is
// there); with neither --db nor --config, the demo campaign in campaign.db (the README's first use).
// A --db that does not exist, without --config, is refused with the line that would create it.
#include <unistd.h>

#include <memory>

#include "campaign/verify_policy.h"
#include "cli/campaign_session.h"
#include "cli/commands.h"
#include "cli/fail.h"

namespace chainlab {

void AddRunCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Run a campaign on this machine: master and local workers");
  AddCampaignOptions(cmd, *o, false);
  cmd->add_option("-j,--processes", o->processes, "Local evaluator processes (default: one per core)");
  CLI::Option* db = cmd->get_option("--db");
  cmd->callback([o, db, exit_code] {
    // run's workers are all this machine's: with two machines required, every result that would
    // change a lineage would wait for a second machine that can never connect (the master binds
    // loopback only). Refused before anything is opened; the config's own setting is the master's
    // to apply (docs/verification.md).
    if (auto n = ParseConfirmMachines(o->confirm_machines); !o->confirm_machines.empty() && n.ok() && n.value() == 2) {
      *exit_code = Fail("run", "--confirm-machines 2: every worker of `chainlab run` is this machine's, so a result "
                               "that changes a lineage would wait forever for a second machine; run `chainlab "
                               "master` and workers on other machines for that (docs/verification.md)");
      return;
    }
    o->bind = "tcp://127.0.0.1:*";
    if (!o->config && db->count() == 0 && access(o->db.c_str(), F_OK) != 0) o->config = "demo";  // bare `run`
    o->create = o->config.has_value();
    *exit_code = RunCampaignSession("run", *o, true, "chainlab run --db " + o->db + " --config demo|trials|variants|paper|FILE");
  });
}

}  // namespace chainlab
