// `chainlab backup --db FILE --to COPY [--force]`: a consistent copy of a campaign database, safe
// while a master writes to it (store/backup.h: SQLite's online backup API). Refuses to overwrite an
// existing COPY unless --force. The copy is one self-contained file that `chainlab status` opens and
// `chainlab run --db COPY` resumes; to restore, cp it over the database while nothing runs. The copy
// is then checked (store/integrity.h QuickCheckFile: it does not change, so the check does not slow a
// live master): the backup API copies pages as they are, so a damaged database gives a damaged copy,
// and that is said, with exit status 2 (the copy is kept: it is what there is).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/fail.h"
#include "store/backup.h"
#include "store/campaign.h"
#include "store/integrity.h"

namespace chainlab {

void AddBackupCommand(CLI::App& app, int* exit_code) {
  auto db = std::make_shared<std::string>();
  auto to = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("backup", "Copy a campaign database safely, also while a master writes to it");
  cmd->add_option("--db", *db, "The campaign database")->required();
  cmd->add_option("--to", *to, "The copy to write (refused if it exists, unless --force)")->required();
  cmd->add_flag("--force", *force, "Replace an existing file at --to");
  cmd->callback([db, to, force, exit_code] {
    // Only a campaign database is copied (the checks of `chainlab status`).
    auto campaign = OpenExistingCampaign(*db);
    if (!campaign.ok()) {
      *exit_code = Fail("backup", campaign.status());
      return;
    }
    campaign.value().store.reset();
    if (Status s = BackupDatabaseFile(*db, *to, *force); !s.ok()) {
      *exit_code = Fail("backup", s.message());
      return;
    }
    auto check = QuickCheckFile(*to);
    if (!check.ok()) {
      *exit_code = Fail("backup", *db + " copied to " + *to + ", but the copy cannot be checked: " +
                                      check.status().message());
      return;
    }
    if (!check.value().intact) {
      *exit_code = Fail("backup", Status::DataLoss(*db + " copied to " + *to +
                                                   ", but the copy is damaged (SQLite's quick_check: " +
                                                   QuickCheckSummary(check.value()) + "), so " + *db +
                                                   " is too: keep an earlier copy, and restore from one "
                                                   "(docs/cluster.md, 5a)"));
      return;
    }
    std::cout << "backup: " << *db << " copied to " << *to << " (quick_check ok)\n";
    *exit_code = 0;
  });
}

}  // namespace chainlab
