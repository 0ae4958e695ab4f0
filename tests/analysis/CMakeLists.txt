# tests/analysis: the unittest files of the Python analysis scripts (analysis/), run with Debian's
# Python (which has numpy and matplotlib; a python3 earlier on the PATH may not). Each imports
# analysis_path.py, which puts analysis/ on sys.path; report_fixture.py is the report tests' fixture.
find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME analysis.render_robot
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_render_robot.py -v)
set_tests_properties(analysis.render_robot PROPERTIES
                     LABELS "integration" ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# chainlab report and chainlab replay end to end: a small real campaign (2.5 minutes on 2 busy cores).
add_test(NAME analysis.report
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_report.py -v)
set_tests_properties(analysis.report PROPERTIES LABELS "integration;slow" TIMEOUT 900
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# chainlab report of a tiny campaign without successes, and its errors (an unwritable --out, files
# that are not campaigns): about 15 s.
add_test(NAME analysis.report_errors
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_report_errors.py -v)
set_tests_properties(analysis.report_errors PROPERTIES LABELS "integration" TIMEOUT 300
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# analysis/campaign_db.py: Fig. 4's views and the trial numbers on databases made in the test.
add_test(NAME analysis.campaign_db
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_campaign_db.py -v)
set_tests_properties(analysis.campaign_db PROPERTIES LABELS "unit")
# analysis/speculation_speedup.py: the window rule on hand-made events, and one small real run.
add_test(NAME analysis.speculation_speedup
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_speculation_speedup.py -v)
set_tests_properties(analysis.speculation_speedup PROPERTIES LABELS "integration"
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# analysis/plateau.py (issue 19): a real one-run campaign's stretch without successes against SQL.
add_test(NAME analysis.plateau
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_plateau.py -v)
set_tests_properties(analysis.plateau PROPERTIES LABELS "integration"
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# analysis/fig1_probe.py (issue 28): the plan's outcome rule, the grid file, one real probe evaluation.
add_test(NAME analysis.fig1_probe
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_fig1_probe.py -v)
set_tests_properties(analysis.fig1_probe PROPERTIES LABELS "integration"
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# The comparison of variants' statistics (analysis/variant_stats.py, report_comparison.py) against
# scipy and hand-computed values on fixture arrays: no campaign, about a second.
add_test(NAME analysis.variant_stats
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_variant_stats.py -v)
set_tests_properties(analysis.variant_stats PROPERTIES LABELS "unit")
# Fig. 4's tests (analysis/fig4_stats.py: Welch, Mann–Whitney with Hodges–Lehmann, Fisher) and their
# families (report_fig4.py) against scipy and enumerations on fixture samples: no campaign, ~10 s.
add_test(NAME analysis.fig4_stats
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_fig4_stats.py -v)
set_tests_properties(analysis.fig4_stats PROPERTIES LABELS "unit")
# chainlab report of a real campaign of 3 variants x 2 trials x 8 runs: per-variant Fig. 4 and Fig. 3
# and the comparison against SQL and scipy (about two minutes on 2 cores).
add_test(NAME analysis.report_variants
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_report_variants.py -v)
set_tests_properties(analysis.report_variants PROPERTIES LABELS "integration;slow" TIMEOUT 900
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# analysis/sensitivity_study.py (issue 28): its tables against SQL, the children's files and
# variant_stats on a real campaign of 3 variants x 4 runs, and its refusals (about a minute).
add_test(NAME analysis.sensitivity_study
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_sensitivity_study.py -v)
set_tests_properties(analysis.sensitivity_study PROPERTIES LABELS "integration" TIMEOUT 600
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>")
# science/sensitivity/paired_shift.py: the paired Hodges–Lehmann shift and its exact interval against
# the sign-pattern enumeration and scipy's exact signed-rank test inverted; no campaign, a second.
add_test(NAME analysis.paired_shift
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_paired_shift.py -v)
set_tests_properties(analysis.paired_shift PROPERTIES LABELS "unit")
# science/fig3/fig3_measures.py: Fig. 3's claw swings, lift-offs and mutations between marks under
# both readings, on hand-made series and lineages; no campaign, a second.
add_test(NAME analysis.fig3_measures
         COMMAND ${DEBIAN_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_fig3_measures.py -v)
set_tests_properties(analysis.fig3_measures PROPERTIES LABELS "unit")
