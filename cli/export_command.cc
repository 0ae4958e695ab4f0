// `chainlab export --db FILE --out DIR [--genomes]`: every table and view of a campaign database as
// CSV in DIR (store/export.h), read-only, also while a master writes; with --genomes, each run's
// current parent as rebuilt from its lineage (Store::ParentAfterGeneration: the nearest stored
// checkpoint, then the run's seeded mutations replayed), checked bit for bit against the parent the
// runs table holds, written as DIR/genomes/run-ID.genome (docs/genome-format.md: what `chainlab eval
// --genome` reads) with DIR/genomes/index.csv naming each file's run. Exit 2 for bad input, 1 if a
// rebuilt genome differs from the stored one (a damaged lineage: the files written say which).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/fail.h"
#include "common/csv.h"
#include "store/campaign.h"
#include "store/export.h"

namespace chainlab {
namespace {

// Writes the genomes; the number of runs whose rebuilt parent differs from the stored one.
Result<int> WriteGenomes(OpenCampaign& campaign, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::IoError("cannot create '" + dir + "': " + ec.message());
  std::ofstream index(dir + "/index.csv", std::ios::binary | std::ios::trunc);
  if (!index) return Status::IoError("cannot write '" + dir + "/index.csv'");
  index << CsvRecord({"run_id", "regime", "trial", "variant", "run_index", "lineage_ordinal", "generation", "fitness",
                      "target_distance", "target_cm", "file", "matches_runs_parent"});
  int differing = 0;
  for (const RunState& run : campaign.runs) {
    auto found = campaign.store->ParentAfterGeneration(campaign.config, run.run_id, std::nullopt);
    if (!found.ok()) return found.status();
    if (!found.value()) continue;  // no parent recorded yet
    const RecordedController& c = *found.value();
    const bool same = c.genome.genes() == run.parent.genes();
    if (!same) ++differing;
    const std::string file = "run-" + std::to_string(run.run_id) + ".genome";
    std::ofstream out(dir + "/" + file, std::ios::binary | std::ios::trunc);
    char fitness[40], distance[40];
    std::snprintf(fitness, sizeof fitness, "%.17g", c.fitness);
    std::snprintf(distance, sizeof distance, "%.17g", c.target_distance);
    out << FormatGenome(c.genome, "run " + std::to_string(run.run_id) + ": its parent at lineage entry " +
                                      std::to_string(c.number) + " (generation " + std::to_string(c.generation) +
                                      "), fitness " + fitness + ", target distance " + distance + " m");
    if (!out) return Status::IoError("writing '" + dir + "/" + file + "' failed");
    index << CsvRecord({std::to_string(run.run_id), std::to_string(run.regime), std::to_string(run.trial),
                        std::to_string(run.variant), std::to_string(run.index), std::to_string(c.number),
                        std::to_string(c.generation), fitness, distance,
                        std::to_string(std::llround(c.target_distance * 100)), file, same ? "1" : "0"});
  }
  if (!index.flush()) return Status::IoError("writing '" + dir + "/index.csv' failed");
  return differing;
}

}  // namespace

void AddExportCommand(CLI::App& app, int* exit_code) {
  auto db = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto genomes = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("export", "Write every table and view of a campaign database as CSV");
  cmd->add_option("--db", *db, "The campaign database")->required();
  cmd->add_option("--out", *out, "The directory to write (created if missing)")->required();
  cmd->add_flag("--genomes", *genomes, "Also each run's current parent, rebuilt from its lineage, in OUT/genomes/");
  cmd->callback([db, out, genomes, exit_code] {
    auto campaign = OpenExistingCampaign(*db);  // the checks of `chainlab status`
    if (!campaign.ok()) {
      *exit_code = Fail("export", campaign.status());
      return;
    }
    std::error_code ec;
    std::filesystem::create_directories(*out, ec);
    if (ec) {
      *exit_code = Fail("export", "cannot create '" + *out + "': " + ec.message());
      return;
    }
    auto tables = ExportTables(*db, *out);
    if (!tables.ok()) {
      *exit_code = Fail("export", tables.status().message());
      return;
    }
    for (const ExportedTable& t : tables.value()) {
      std::cout << *out << "/" << t.name << ".csv: " << t.rows << (t.rows == 1 ? " row" : " rows")
                << (t.view ? " (view)" : "") << "\n";
    }
    *exit_code = 0;
    if (*genomes) {
      auto differing = WriteGenomes(campaign.value(), *out + "/genomes");
      if (!differing.ok()) {
        *exit_code = Fail("export", differing.status().message());
        return;
      }
      std::cout << *out << "/genomes: " << campaign.value().runs.size() << " runs' current parents, rebuilt from "
                << "the lineage (index.csv)\n";
      if (differing.value() > 0) {
        std::cerr << "export: " << differing.value()
                  << " rebuilt parents differ from the runs table's (index.csv: matches_runs_parent = 0)\n";
        *exit_code = 1;
      }
    }
  });
}

}  // namespace chainlab
