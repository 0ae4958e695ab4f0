# tests/integration/systemd: deploy/systemd's units through `systemd-analyze verify` and `security`,
# and their command lines run against the built binary. Fails if systemd-analyze is missing. ~10 s.
add_test(NAME integration.systemd_units COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/systemd_units_test.sh $<TARGET_FILE:chainlab>)
set_tests_properties(integration.systemd_units PROPERTIES LABELS "integration" TIMEOUT 300)
