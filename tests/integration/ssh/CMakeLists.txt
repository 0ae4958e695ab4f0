# tests/integration/ssh: deploy/ssh/chainlab-workers against two sshd instances the test starts on
# loopback (its own host and user keys, known_hosts and ssh config): start, status, a campaign, stop.
# Needs root (sshd) and openssh-server; without them it fails.
add_test(NAME integration.ssh_workers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ssh_workers_test.sh $<TARGET_FILE:chainlab>)
set_tests_properties(integration.ssh_workers PROPERTIES LABELS "integration;slow" TIMEOUT 400)
