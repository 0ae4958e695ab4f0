#include "dashboard/server.h"

#include <spdlog/spdlog.h>

#include <memory>

#include "dashboard/server_impl.h"

namespace chainlab {
namespace {

// Threads that answer the requests the door lets in (dashboard/door.h): twice one address's cap,
// so that one address can hold at most half of them.
constexpr int kRequestThreads = 2 * kConnectionsPerAddress;

void AddStaticRoutes(DashboardServer::Impl& impl) {
  impl.http.Get(R"(.*)", [&impl](const httplib::Request& req, httplib::Response& res) {
    auto it = impl.files.find(req.path);
    if (it == impl.files.end()) return SendError(res, 404, "no file " + req.path);
    res.set_header("Cache-Control", "no-cache");
    res.set_content(it->second.content, it->second.content_type.c_str());
  });
}

}  // namespace

void SendJson(httplib::Response& res, const std::string& body, int status) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "application/json");
}

DashboardServer::DashboardServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

DashboardServer::~DashboardServer() {
  impl_->stop_requested = true;
  impl_->replays.reset();  // stops running replays before the rest goes
}

Result<std::unique_ptr<DashboardServer>> DashboardServer::Create(DashboardOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->options = std::move(options);
  DashboardOptions& o = impl->options;
  impl->front = FrontOptions{"dashboard", o.bind, o.token, /*token_cookie=*/true};
  if (Status s = RequireTokenOffLoopback(impl->front, "--bind", "--token-file"); !s.ok()) return s;
  auto reader = CampaignReader::Open(o.db);
  if (!reader.ok()) return reader.status();
  impl->reader = std::move(reader).value();
  auto files = StaticFiles(o.web_dir, o.three_dir);
  if (!files.ok()) return files.status();
  impl->files = std::move(files).value();
  impl->replays = std::make_unique<ReplayService>(
      ReplayServiceOptions{o.chainlab, o.db, o.scratch_dir, 2, 16, 16, std::chrono::seconds(o.replay_seconds)});

  InstallFront(impl->front, impl->http);
  AddApiRoutes(*impl);
  AddStaticRoutes(*impl);

  auto door = Door::Listen(o.bind);
  if (!door.ok()) return door.status();
  impl->door = std::move(door).value();
  return std::unique_ptr<DashboardServer>(new DashboardServer(std::move(impl)));
}

int DashboardServer::port() const { return impl_->door->port(); }

Status DashboardServer::Serve(const std::atomic<bool>& stop) {
  const std::function<bool()> stopping = [&] { return stop.load() || impl_->stop_requested.load(); };
  Status status = ServeBehindDoor(*impl_->door, impl_->http, kRequestThreads, stopping);
  if (!status.ok()) return Status::IoError("the dashboard's listening socket failed: " + status.message());
  return Status::Ok();
}

void DashboardServer::Stop() { impl_->stop_requested = true; }

}  // namespace chainlab
