// `chainlab master`: the master alone, for workers on other machines (cli/campaign_session.h). It
// resumes the campaign in --db; it creates one only with --create (and --config), so that a wrong or
// missing path (an unmounted disk, a typo in a unit's environment) is refused, never a new campaign.
#include <memory>

#include "cli/campaign_session.h"
#include "cli/commands.h"

namespace chainlab {

void AddMasterCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<CampaignOptions>();
  CLI::App* cmd = app.add_subcommand("master", "Run a campaign's master: resume it from its database (or --create it)");
  AddCampaignOptions(cmd, *o, true);
  cmd->add_flag("--create", o->create,
                "Create the campaign from --config if the database is missing (once; a later start resumes it)");
  cmd->add_option("--bind", o->bind, "Endpoint to listen on, e.g. tcp://*:5555")->capture_default_str();
  cmd->add_flag("--insecure", o->insecure, "Allow binding a non-loopback address without authentication");
  // One name for a key-pair file on every side, the worker's too: --curve-key. --curve-secret, the
  // master's former name, stays an alias so that existing command lines, env files and job scripts
  // go on working.
  cmd->add_option("--curve-key,--curve-secret", o->curve_secret,
                  "The master's key pair (FILE.key from chainlab keygen); needs --allow. --curve-secret is its "
                  "former name, still accepted");
  cmd->add_option("--allow", o->allow,
                  "Worker public keys let in: a folder of *.pub files or a file of keys, one a line");
  cmd->add_flag("--allow-null", o->allow_null, "Accept null evaluators (benchmarks)");
  cmd->add_option("--endpoint-file", o->endpoint_file, "Write the bound endpoint to this file (with --bind ...:*)");
  cmd->callback([o, exit_code] {
    const std::string hint = "chainlab create --db " + o->db + " --config " + o->config.value_or("CONFIG");
    *exit_code = RunCampaignSession("master", *o, false, hint);
  });
}

}  // namespace chainlab
