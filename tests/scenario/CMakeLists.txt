shc_add_cli_test(scenario_paper_7_2_test SOURCES paper_7_2_test.cc DEPS shc::planning nlohmann_json::nlohmann_json shc_test_support
             LABELS scenario TIMEOUT 300)
