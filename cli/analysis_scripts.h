// Finding and running the Python analysis scripts (analysis/*.py) from `chainlab report` and
// `chainlab replay --frames`, and finding the dashboard's page: they are installed with chainlab under
// share/chainlab/analysis (the page under share/chainlab/dashboard), and the scripts run with Debian's /usr/bin/python3
// (which has numpy, scipy and matplotlib; a pyenv python3 may not).
#pragma once

#include <string>
#include <vector>

#include "common/self_executable.h"  // SelfExecutable: the chainlab the scripts call back
#include "common/status.h"

namespace chainlab {

// The path of analysis script `name` (e.g. "report.py"), looked for in order: $CHAINLAB_ANALYSIS_DIR;
// <this executable's directory>/../share/chainlab/analysis (an installed chainlab); the source tree's
// analysis/ this chainlab was built from. NotFound, naming every place tried, if none has it.
Result<std::string> FindAnalysisScript(const std::string& name);

// The path of store/fig4.sql (Fig. 4's views, which analysis/campaign_db.py reads), looked for in
// order: $CHAINLAB_STORE_DIR; <this executable's directory>/../share/chainlab/store; the source
// tree's store/. NotFound, naming every place tried, if none has it.
Result<std::string> FindFig4Sql();

// The folder of the dashboard's page (index.html, app.js, style.css), looked for in order:
// $CHAINLAB_DASHBOARD_DIR; <this executable's directory>/../share/chainlab/dashboard; the source
// tree's dashboard/web. NotFound, naming every place tried, if none has index.html.
Result<std::string> FindDashboardWebDir();

// Runs `python script args...` (python: $CHAINLAB_PYTHON, else /usr/bin/python3) in the foreground
// with stdin/stdout/stderr inherited (common/subprocess.h: it dies with chainlab), and returns its
// exit status (128 + signal if it was killed). Error if it cannot be started.
Result<int> RunPythonScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace chainlab
