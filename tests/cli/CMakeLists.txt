shc_add_test(cli_model_test SOURCES model_cli_test.cc DEPS nlohmann_json::nlohmann_json shc_test_support LABELS cli)
target_compile_definitions(cli_model_test PRIVATE SHC_CLI="$<TARGET_FILE:shc>")
add_dependencies(cli_model_test shc)
