shc_add_cli_test(cli_model_test SOURCES model_cli_test.cc DEPS nlohmann_json::nlohmann_json shc_test_support LABELS cli)
shc_add_cli_test(cli_report_test SOURCES report_cli_test.cc DEPS nlohmann_json::nlohmann_json shc::campaign shc::report SQLite::SQLite3 shc_test_support LABELS cli)
# 600 s: on a heavily loaded machine (load 15 on 2 cores) LmiDesignsAreIdenticalInEveryProcess alone
# took 154 s and the whole binary passed 300 s (scripts/test, 2026-12-19).
shc_add_cli_test(cli_campaign_test SOURCES campaign_cli_test.cc DEPS nlohmann_json::nlohmann_json SQLite::SQLite3 shc_test_support LABELS cli TIMEOUT 600)
shc_add_cli_test(cli_fdd_test SOURCES fdd_cli_test.cc DEPS nlohmann_json::nlohmann_json shc_test_support LABELS cli TIMEOUT 300)
shc_add_cli_test(cli_reliability_test SOURCES reliability_cli_test.cc DEPS shc::campaign SQLite::SQLite3 shc_test_support LABELS cli TIMEOUT 300)
if(SHC_WITH_MPI)  # the writer lock of an MPI run's rank 0
  target_compile_definitions(cli_reliability_test PRIVATE SHC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
if(SHC_WITH_MPI)  # mpirun -np 3 shc campaign run --mpi (docs/SCALING.md)
  shc_add_cli_test(cli_mpi_test SOURCES mpi_cli_test.cc DEPS SQLite::SQLite3 shc_test_support LABELS cli TIMEOUT 300)
  target_compile_definitions(cli_mpi_test PRIVATE SHC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
shc_add_cli_test(cli_world_test SOURCES world_cli_test.cc DEPS nlohmann_json::nlohmann_json SQLite::SQLite3 shc_test_support LABELS cli TIMEOUT 300)
shc_add_cli_test(cli_input_test SOURCES input_cli_test.cc DEPS SQLite::SQLite3 shc_test_support LABELS cli TIMEOUT 300)
shc_add_cli_test(cli_fuzz_test SOURCES fuzz_cli_test.cc DEPS shc_test_support LABELS cli TIMEOUT 300)
# The demo slice's content hash: 6758c6119eb72d2d at main fe272db (before the flight loop's
# components) and at main 22961e6; bb63c12271f35919 since the safety fields (issue 13), which add
# hashed columns: all 80 rows equal main 22961e6's in every one of its 35 columns but the wall clock.
shc_add_cli_test(cli_arms_test SOURCES arms_cli_test.cc DEPS SQLite::SQLite3 shc_test_support LABELS cli TIMEOUT 600)
target_compile_definitions(cli_arms_test PRIVATE DEMO_LIMIT_40_HASH="bb63c12271f35919")
# campaigns/path.toml under --limit (issue 13): 12 flights x 4 arms of 120 s, lmi, dispersed obstacle.
shc_add_cli_test(cli_outcomes_test SOURCES outcomes_cli_test.cc DEPS nlohmann_json::nlohmann_json SQLite::SQLite3 shc_test_support LABELS cli TIMEOUT 900)
# campaign run --until / [stopping], campaign search (docs/adaptive.md)
shc_add_cli_test(cli_adaptive_test SOURCES adaptive_cli_test.cc DEPS SQLite::SQLite3 nlohmann_json::nlohmann_json shc_test_support LABELS cli TIMEOUT 600)
