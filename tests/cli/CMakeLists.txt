# tests/cli: the subcommands, run as processes (CHAINLAB_BINARY).
chainlab_test(eval_command_test SOURCES eval_command_test.cc LIBS chainlab_sim nlohmann_json::nlohmann_json LABELS integration)
chainlab_test(keygen_command_test SOURCES keygen_command_test.cc LIBS chainlab_curve LABELS integration)
chainlab_test(summary_test SOURCES summary_test.cc LIBS chainlab_cli_text LABELS unit)
