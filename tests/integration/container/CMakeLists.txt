# tests/integration/container: the container image (deploy/container/) built from this build's bundle
# by its one command, saved as an OCI archive and loaded back, and run with podman: --version, keys
# made in the image, and the small campaign in three containers (a master and two workers) to the
# build's lineage hash. Needs root and podman (deploy/install-deps.sh); skips (77) only where no
# container can run. About two minutes on 2 cores.
add_test(NAME integration.container COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/container_test.sh $<TARGET_FILE:chainlab>)
set_tests_properties(integration.container PROPERTIES LABELS "integration;slow" TIMEOUT 900 SKIP_RETURN_CODE 77)
