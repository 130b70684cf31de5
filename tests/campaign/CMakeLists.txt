shc_add_test(campaign_dispersion_test SOURCES dispersion_test.cc DEPS shc::campaign LABELS unit)
shc_add_test(campaign_design_test SOURCES design_test.cc DEPS shc::campaign LABELS unit)
shc_add_cli_test(campaign_store_test
  SOURCES store_test.cc batch_writer_test.cc store_cli_test.cc
  DEPS shc::campaign SQLite::SQLite3 nlohmann_json::nlohmann_json shc_test_support LABELS unit TIMEOUT 120)
shc_add_test(campaign_spec_test SOURCES spec_test.cc DEPS shc::campaign LABELS unit)
shc_add_test(campaign_spec_schema_test SOURCES spec_schema_test.cc DEPS shc::campaign nlohmann_json::nlohmann_json LABELS unit)
shc_add_test(campaign_spec_fields_test SOURCES spec_fields_test.cc DEPS shc::campaign nlohmann_json::nlohmann_json LABELS unit)
shc_add_test(campaign_world_spec_test SOURCES world_spec_test.cc DEPS shc::campaign shc_test_support)
# The flight record's one field list: results.sql, JSON, MPI wire form and the round trips.
if(SHC_WITH_MPI)
  shc_add_test(campaign_record_fields_test SOURCES record_fields_test.cc
    DEPS shc::campaign shc::campaign_mpi SQLite::SQLite3 nlohmann_json::nlohmann_json shc_test_support LABELS unit)
  target_compile_definitions(campaign_record_fields_test PRIVATE SHC_TEST_MPI=1)
else()
  shc_add_test(campaign_record_fields_test SOURCES record_fields_test.cc
    DEPS shc::campaign SQLite::SQLite3 nlohmann_json::nlohmann_json shc_test_support LABELS unit)
endif()
shc_add_test(campaign_safety_spec_test SOURCES safety_spec_test.cc DEPS shc::campaign LABELS unit)
shc_add_test(campaign_search_test SOURCES search_test.cc DEPS shc::campaign LABELS unit)
shc_add_test(campaign_search_boundary_test SOURCES search_boundary_test.cc DEPS shc::campaign LABELS scenario TIMEOUT 900)
shc_add_test(campaign_stopping_test SOURCES stopping_test.cc DEPS shc::campaign LABELS unit)
