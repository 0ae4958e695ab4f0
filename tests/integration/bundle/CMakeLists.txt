# tests/integration/bundle: the relocatable bundle (deploy/bundle/) made from this build and run in a
# root that holds nothing but it (chroot, new mount, PID and network namespaces): --version,
# worker --check, a small campaign's lineage hash and a replay, against the build's. Needs root.
# About a minute on 2 cores.
add_test(NAME integration.bundle COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bundle_test.sh $<TARGET_FILE:chainlab>)
set_tests_properties(integration.bundle PROPERTIES LABELS "integration;slow" TIMEOUT 600)
