shc_add_test(scenario_paper_7_2_test SOURCES paper_7_2_test.cc DEPS shc::planning nlohmann_json::nlohmann_json shc_test_support
             LABELS scenario TIMEOUT 300)
target_compile_definitions(scenario_paper_7_2_test PRIVATE SHC_CLI="$<TARGET_FILE:shc>")
add_dependencies(scenario_paper_7_2_test shc)
