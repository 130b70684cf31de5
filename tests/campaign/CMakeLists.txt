shc_add_test(campaign_dispersion_test SOURCES dispersion_test.cc DEPS shc::campaign LABELS unit)
shc_add_test(campaign_design_test SOURCES design_test.cc DEPS shc::campaign LABELS unit)
shc_add_test(campaign_store_test
  SOURCES store_test.cc batch_writer_test.cc store_cli_test.cc
  DEPS shc::campaign SQLite::SQLite3 shc_test_support LABELS unit TIMEOUT 120)
target_compile_definitions(campaign_store_test PRIVATE SHC_CLI="$<TARGET_FILE:shc>")
add_dependencies(campaign_store_test shc)
shc_add_test(campaign_spec_test SOURCES spec_test.cc DEPS shc::campaign LABELS unit)
shc_add_test(campaign_spec_schema_test SOURCES spec_schema_test.cc DEPS shc::campaign nlohmann_json::nlohmann_json LABELS unit)
shc_add_test(campaign_world_spec_test SOURCES world_spec_test.cc DEPS shc::campaign shc_test_support)
