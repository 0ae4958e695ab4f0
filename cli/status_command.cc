// `chainlab status --db FILE [--lineage-hash]`: the summary of any campaign database, running or
// not, opened read-only; --lineage-hash prints only the determinism hash (store/lineage_hash.h).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/fail.h"
#include "cli/summary.h"
#include "store/campaign.h"

namespace chainlab {

void AddStatusCommand(CLI::App& app, int* exit_code) {
  auto db = std::make_shared<std::string>();
  auto hash = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("status", "Print the summary of a campaign database");
  cmd->add_option("--db", *db, "The campaign database")->required();
  cmd->add_flag("--lineage-hash", *hash, "Print only the hash of the lineage, scaffold and success tables");
  cmd->callback([db, hash, exit_code] {
    auto campaign = OpenExistingCampaign(*db);
    if (!campaign.ok()) {
      *exit_code = Fail("status", campaign.status().message());
      return;
    }
    Store& store = *campaign.value().store;
    auto text = *hash ? store.LineageHash() : FormatSummary(store);
    if (!text.ok()) {
      *exit_code = Fail("status", text.status().message());
      return;
    }
    std::cout << text.value() << (*hash ? "\n" : "");
    *exit_code = 0;
  });
}

}  // namespace chainlab
