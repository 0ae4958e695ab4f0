# dashboard/: `chainlab dashboard`'s server: a read-only view of a campaign database over HTTP
# (cpp-httplib, Debian's libcpp-httplib-dev, behind our door: door.h), the JSON API of docs/dashboard.md and the page in web/.
# It reads the campaign through store/ (typed rows; it holds no SQL) and never runs one: it links
# neither the master (ZeroMQ) nor the simulator (replays run `chainlab replay` as a child); both
# are checked below.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(chainlab_dashboard STATIC
  access.cc
  admitted_stream.cc
  api.cc
  campaign_json.cc
  connection_limit.cc
  door.cc
  http_front.cc
  metrics_server.cc
  replay_service.cc
  server.cc
  socket.cc
  trace_json.cc
  variant_comparison.cc
)
target_link_libraries(chainlab_dashboard PUBLIC chainlab_store nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)

chainlab_forbid_simulator(chainlab_dashboard)
chainlab_forbid_network(chainlab_dashboard)

# The page: installed beside the analysis scripts; from the build tree, the source's web/ is used.
install(DIRECTORY web/ DESTINATION share/chainlab/dashboard)
