# tests/docs: the docs against the code. docs_flags_test.py checks that every flag a doc's command
# line gives to chainlab, chainlab.sbatch, chainlab-workers.sbatch or chainlab-workers exists in that
# program's --help, and that the defaults the docs quote are the ones --help prints. Seconds.
add_test(NAME docs.flags_in_help COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_flags_test.py $<TARGET_FILE:chainlab>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.flags_in_help PROPERTIES LABELS integration TIMEOUT 120)
