// `chainlab status --db FILE [--lineage-hash | --run-hashes]`: the summary of any campaign database,
// running or not, opened read-only; --lineage-hash prints only the determinism hash
// (store/lineage_hash.h); --run-hashes one line per run: its place, variant and its own lineage hash
// (without its run id, so that the same run of two campaigns numbered differently compares equal).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/fail.h"
#include "cli/summary.h"
#include "store/campaign.h"

namespace chainlab {
namespace {

// "regime R trial T variant NAME index I HASH" per run, in run order.
Result<std::string> RunHashes(const OpenCampaign& campaign) {
  std::string out;
  for (const RunState& run : campaign.runs) {
    auto hash = campaign.store->RunLineageHash(run.run_id);
    if (!hash.ok()) return hash.status();
    out += "regime " + std::to_string(run.regime) + " trial " + std::to_string(run.trial) + " variant " +
           VariantName(campaign.config, run.variant) + " index " + std::to_string(run.index) + " " + hash.value() +
           "\n";
  }
  return out;
}

}  // namespace

void AddStatusCommand(CLI::App& app, int* exit_code) {
  auto db = std::make_shared<std::string>();
  auto hash = std::make_shared<bool>(false);
  auto run_hashes = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("status", "Print the summary of a campaign database");
  cmd->add_option("--db", *db, "The campaign database")->required();
  cmd->add_flag("--lineage-hash", *hash, "Print only the hash of the lineage, scaffold and success tables");
  cmd->add_flag("--run-hashes", *run_hashes,
                "Print each run's place (regime, trial, variant, index) and the hash of its own lineage");
  cmd->callback([db, hash, run_hashes, exit_code] {
    auto campaign = OpenExistingCampaign(*db);
    if (!campaign.ok()) {
      *exit_code = Fail("status", campaign.status().message());
      return;
    }
    Store& store = *campaign.value().store;
    auto text = *run_hashes ? RunHashes(campaign.value()) : *hash ? store.LineageHash() : FormatSummary(store);
    if (!text.ok()) {
      *exit_code = Fail("status", text.status().message());
      return;
    }
    std::cout << text.value() << (*hash && !*run_hashes ? "\n" : "");
    *exit_code = 0;
  });
}

}  // namespace chainlab
