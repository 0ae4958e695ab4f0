# tests/integration/keys: the key steps of deploy/systemd/README.md (useradd, folders, keygen --owner,
# in a private copy of /etc) and of docs/cluster.md (shared storage), and both files' creating steps
# (`chainlab create`), run as they stand; master (on the created database, as the unit runs it) and
# worker then run as user chainlab with the example env files' keys. Needs root. About 12 s.
add_test(NAME integration.key_steps COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/key_steps_test.sh $<TARGET_FILE:chainlab>)
set_tests_properties(integration.key_steps PROPERTIES LABELS integration TIMEOUT 180)
