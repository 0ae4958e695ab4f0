// `chainlab report --db FILE --out DIR [--run ID]`: the paper's figures and tables for a campaign
// database, a thin wrapper over analysis/report.py (cli/analysis_scripts.h finds and runs it); the
// script calls this executable back for its replays. Exit status: the script's.
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/analysis_scripts.h"
#include "cli/commands.h"
#include "cli/fail.h"

namespace chainlab {

void AddReportCommand(CLI::App& app, int* exit_code) {
  auto db = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto run = std::make_shared<std::optional<int>>();
  CLI::App* cmd = app.add_subcommand("report", "Write the paper's figures and tables for a campaign database");
  cmd->add_option("--db", *db, "The campaign database")->required();
  cmd->add_option("--out", *out, "Folder for report.md and the PNG figures")->required();
  cmd->add_option("--run", *run, "The run of Figs. 1 and 3 (default: the best run of regime I, trial 1)");
  cmd->callback([db, out, run, exit_code] {
    auto script = FindAnalysisScript("report.py");
    if (!script.ok()) {
      *exit_code = Fail("report", script.status().message());
      return;
    }
    // Fig. 4's views are chainlab's (store/fig4.sql), wherever the scripts were found.
    auto fig4_sql = FindFig4Sql();
    if (!fig4_sql.ok()) {
      *exit_code = Fail("report", fig4_sql.status().message());
      return;
    }
    setenv("CHAINLAB_FIG4_SQL", fig4_sql.value().c_str(), 1);
    std::vector<std::string> args{"--db", *db, "--out", *out, "--chainlab", SelfExecutable()};
    if (*run) args.insert(args.end(), {"--run", std::to_string(**run)});
    auto code = RunPythonScript(script.value(), args);
    if (!code.ok()) {
      *exit_code = Fail("report", code.status().message());
      return;
    }
    *exit_code = code.value();
  });
}

}  // namespace chainlab
