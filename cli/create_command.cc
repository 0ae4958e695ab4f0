// `chainlab create --db F --config C`: the one step that makes a campaign database, for the masters
// that never make one themselves (`chainlab master` without --create, its systemd unit, the Slurm
// job). Refuses a database that exists already (nothing is written to it); prints how to start the
// campaign. The campaign records this machine's numerics fingerprint, as a master's would.
#include <unistd.h>

#include <iostream>
#include <memory>
#include <string>

#include "cli/campaign_session.h"
#include "cli/commands.h"
#include "cli/fail.h"

namespace chainlab {

void AddCreateCommand(CLI::App& app, int* exit_code) {
  struct Options {
    std::string db;
    std::string config;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("create", "Create a campaign database from a config, to be run by `chainlab master` or `run`");
  cmd->add_option("--db", o->db, "The campaign database to create (SQLite); refused if the file exists")->required();
  cmd->add_option("--config", o->config, "demo, trials, variants, paper, or a TOML file (docs/config.md)")->required();
  cmd->callback([o, exit_code] {
    if (access(o->db.c_str(), F_OK) == 0) {
      *exit_code = Fail("create", "'" + o->db + "' exists already: nothing was written to it. Resume its campaign with "
                                  "`chainlab master --db " + o->db + " ...` or `chainlab run --db " + o->db +
                                  "`, or give another --db");
      return;
    }
    std::unique_ptr<CampaignLock> lock;
    std::string numerics;
    auto created = OpenSessionCampaign(o->db, o->config, true, &lock, &numerics);
    if (!created.ok()) {
      *exit_code = Fail("create", created.status());
      return;
    }
    const OpenCampaign& campaign = created.value();
    std::cout << "created campaign '" << campaign.config.name << "' in " << o->db << " (" << campaign.runs.size()
              << " runs, numerics " << campaign.fingerprints.numerics << "); start it with `chainlab master --db " << o->db << " ...` (workers on other machines) or "
              << "`chainlab run --db " << o->db << "` (this machine)\n";
    *exit_code = kExitOk;
  });
}

}  // namespace chainlab
