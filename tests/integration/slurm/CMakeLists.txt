# tests/integration/slurm: deploy/slurm/chainlab.sbatch on a two-node Slurm cluster brought up in
# network namespaces (sbatch, scancel mid-run, resubmit, same lineage hash as a local run, a job of
# refused workers failing). Needs root and the Slurm and munge packages of deploy/install-deps.sh;
# without them it fails. About 3 min on 2 cores (with the workers-only job).
add_test(NAME integration.slurm_campaign COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_campaign_test.sh $<TARGET_FILE:chainlab>)
set_tests_properties(integration.slurm_campaign PROPERTIES LABELS "integration;slow" TIMEOUT 800)
