# tests/cli: the subcommands, run as processes (CHAINLAB_BINARY).
chainlab_test(eval_command_test SOURCES eval_command_test.cc LIBS chainlab_sim nlohmann_json::nlohmann_json LABELS integration)
chainlab_test(keygen_command_test SOURCES keygen_command_test.cc LIBS chainlab_curve LABELS integration)
chainlab_test(summary_test SOURCES summary_test.cc LIBS chainlab_cli_text LABELS unit)
chainlab_test(campaign_progress_test SOURCES campaign_progress_test.cc LIBS chainlab_cli_text LABELS unit)
# status --json and --watch beside a running campaign, and on a finished one: ~60 s.
chainlab_test(status_command_test SOURCES status_command_test.cc LIBS chainlab_master chainlab_worker nlohmann_json::nlohmann_json LABELS integration slow)
# backup of a live campaign; the copy and the original resumed to the same lineage: ~60-90 s.
chainlab_test(backup_command_test SOURCES backup_command_test.cc LIBS chainlab_master chainlab_worker LABELS integration slow)
# export (every table and view, --genomes) of a finished small campaign, against SQL: ~30 s.
chainlab_test(export_command_test SOURCES export_command_test.cc LIBS chainlab_store LABELS integration slow)
# cost: a real measurement of a fraction of a second per robot, and the arithmetic on it: ~5 s.
chainlab_test(cost_command_test SOURCES cost_command_test.cc LIBS chainlab_common LABELS integration)
# --log-file on run (master and its workers), a closing error in the file, appending; UTC times,
# --log-format json, SIGHUP reopening the file or stopping: ~90 s.
chainlab_test(log_file_test SOURCES log_file_test.cc LIBS chainlab_store nlohmann_json::nlohmann_json LABELS integration slow)
# A damaged database refused by run, master and grow, named by status; status's resume verdict: two
# finished small campaigns, ~60-90 s.
chainlab_test(damaged_database_test SOURCES damaged_database_test.cc LIBS chainlab_store nlohmann_json::nlohmann_json LABELS integration slow)
# Every exit code of common/exit_codes.h from the real command (and the creating step): ~30 s.
chainlab_test(exit_codes_test SOURCES exit_codes_test.cc LIBS chainlab_store LABELS integration)
# --metrics scraped for real and parsed with Debian's python3-prometheus-client, against SQL; the
# token off loopback; `run --metrics`: ~90 s.
find_program(METRICS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME cli.metrics_scrape
         COMMAND ${METRICS_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p test_metrics_scrape.py -v)
set_tests_properties(cli.metrics_scrape PROPERTIES LABELS "integration;slow" TIMEOUT 600
                     ENVIRONMENT "CHAINLAB_BINARY=$<TARGET_FILE:chainlab>;CHAINLAB_SMALL_CONFIG=${PROJECT_SOURCE_DIR}/tests/integration/small.toml")
