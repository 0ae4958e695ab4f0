# tests/deploy: the launchers' own argument and environment checks (deploy/build.sh, install-deps.sh,
# container/build-image.sh, slurm/*.sbatch), with stand-ins for srun and scontrol. Seconds.
add_test(NAME deploy.launcher_arguments COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/launcher_arguments_test.sh)
set_tests_properties(deploy.launcher_arguments PROPERTIES LABELS integration TIMEOUT 120)
