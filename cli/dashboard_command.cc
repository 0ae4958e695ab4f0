// `chainlab dashboard --db FILE [--bind 127.0.0.1:8080] [--token-file F] [--replay-seconds N]`: a
// web view of a campaign, finished or being written right now (dashboard/server.h). It opens
// the database read-only and never writes to it. A bind that other machines can reach needs a token
// file. The robot models of the 3D replay come from the simulator here (worker/model_description.h),
// the replays from `chainlab replay` child processes: the dashboard's library never simulates.
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/analysis_scripts.h"
#include "cli/commands.h"
#include "cli/fail.h"
#include "common/net_address.h"
#include "common/self_executable.h"
#include "common/stop_signal.h"
#include "dashboard/server.h"
#include "worker/model_description.h"
#include "worker/robot_model.h"

namespace chainlab {
namespace {

// Where Debian's libjs-three puts three.js (three.min.js, examples/js/controls/OrbitControls.js).
constexpr const char* kDefaultThreeDir = "/usr/share/javascript/three";

// three.js's folder: $CHAINLAB_THREE_DIR; a bundle's own copy (<bundle>/share/javascript/three,
// deploy/bundle/make-bundle.sh); Debian's.
std::string ThreeDir() {
  const char* three = std::getenv("CHAINLAB_THREE_DIR");
  if (three != nullptr && *three != '\0') return three;
  const std::filesystem::path bundled =
      std::filesystem::path(SelfExecutable()).parent_path() / ".." / "share" / "javascript" / "three";
  if (!BundleName().empty() && std::filesystem::exists(bundled / "three.min.js")) return bundled.string();
  return kDefaultThreeDir;
}

struct DashboardCommandOptions {
  std::string db;
  std::string bind = "127.0.0.1:" + std::to_string(kDefaultDashboardPort);
  std::string token_file;
  int replay_seconds = 120;
};

// A private scratch folder for the replays' traces, removed when the dashboard ends.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "chainlab-dashboard-XXXXXX").string();
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

int Dashboard(const DashboardCommandOptions& o) {
  if (o.replay_seconds < 1) return Fail("dashboard", "--replay-seconds must be >= 1");
  auto bind = ParseBindAddress(o.bind);
  if (!bind.ok()) return Fail("dashboard", bind.status().message());
  DashboardOptions options;
  options.db = o.db;
  options.bind = bind.value();
  if (!o.token_file.empty()) {
    auto token = ReadTokenFile(o.token_file);
    if (!token.ok()) return Fail("dashboard", token.status().message());
    options.token = token.value();
  }
  auto web = FindDashboardWebDir();
  if (!web.ok()) return Fail("dashboard", web.status().message());
  options.web_dir = web.value();
  options.three_dir = ThreeDir();
  if (!std::filesystem::exists(options.three_dir + "/three.min.js")) {
    return Fail("dashboard", "three.js is missing: no " + options.three_dir +
                                 "/three.min.js (install Debian's libjs-three, e.g. deploy/install-deps.sh, or set "
                                 "CHAINLAB_THREE_DIR)");
  }
  for (Morphology m : {Morphology::kQuadruped, Morphology::kHexapod}) {
    nlohmann::json model = DescribeModel(RobotModelFor(m));
    model["fingerprint"] = ModelFingerprint();
    options.models[std::string(MorphologyName(m))] = std::move(model);
  }
  options.chainlab = SelfExecutable();
  options.replay_seconds = o.replay_seconds;
  ScratchFolder scratch;
  if (scratch.path().empty()) return Fail("dashboard", "cannot make a scratch folder for replays in the temp folder");
  options.scratch_dir = scratch.path();

  const std::atomic<bool>& stop = InstallStopSignalHandlers();
  auto server = DashboardServer::Create(std::move(options));
  if (!server.ok()) return Fail("dashboard", server.status().message());
  const std::string host = BracketedHost(bind.value().host);
  std::printf("chainlab dashboard: %s on http://%s:%d/%s (read-only; Ctrl-C stops it)\n", o.db.c_str(), host.c_str(),
              server.value()->port(), o.token_file.empty() ? "" : "?token=TOKEN (the token in the token file)");
  std::fflush(stdout);
  if (Status s = server.value()->Serve(stop); !s.ok()) return Fail("dashboard", s.message());
  return 0;
}

}  // namespace

void AddDashboardCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<DashboardCommandOptions>();
  CLI::App* cmd = app.add_subcommand("dashboard", "Serve a live web view of a campaign database (read-only)");
  cmd->add_option("--db", o->db, "The campaign database")->required();
  cmd->add_option("--bind", o->bind, "HOST:PORT to listen on (port 0: any free port)")->capture_default_str();
  cmd->add_option("--token-file", o->token_file,
                  "A file whose first line is the token every request must carry (required off loopback)");
  cmd->add_option("--replay-seconds", o->replay_seconds, "Stop a replay that takes longer than this")
      ->capture_default_str();
  cmd->callback([o, exit_code] { *exit_code = Dashboard(*o); });
}

}  // namespace chainlab
