# tests/campaign: one test file per module of campaign/ (config, presets, the hill climber). They
# link the campaign library alone: no database, no network, no simulator.
chainlab_test(campaign_config_test SOURCES campaign_config_test.cc LIBS chainlab_campaign LABELS unit)
chainlab_test(hill_climber_test SOURCES hill_climber_test.cc LIBS chainlab_campaign LABELS unit)
chainlab_test(hill_climber_budget_test SOURCES hill_climber_budget_test.cc LIBS chainlab_campaign LABELS unit)
chainlab_test(campaign_growth_test SOURCES growth_test.cc LIBS chainlab_campaign LABELS unit)
chainlab_test(open_choices_test SOURCES open_choices_test.cc LIBS chainlab_campaign LABELS unit)
target_compile_definitions(open_choices_test PRIVATE CHAINLAB_MODEL_DOC="${PROJECT_SOURCE_DIR}/docs/model.md"
                                                     CHAINLAB_CONFIG_DOC="${PROJECT_SOURCE_DIR}/docs/config.md")
chainlab_test(campaign_cost_test SOURCES campaign_cost_test.cc LIBS chainlab_campaign LABELS unit)
