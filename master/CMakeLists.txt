# master/: the campaign side (hill climbers, scaffold, scheduler, SQLite store; issue 3) and, for now,
# the `chainlab` executable that assembles every subcommand.
add_executable(chainlab chainlab.cc)
target_link_libraries(chainlab PRIVATE chainlab_worker_commands)
install(TARGETS chainlab RUNTIME DESTINATION bin)
