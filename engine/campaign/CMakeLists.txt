shc_add_library(campaign
  SOURCES
    dispersion.cc
    design.cc
    store.cc
    flight_row.cc
    batch_writer.cc
    spec.cc
    runner.cc
    record_json.cc
  DEPS shc::common Boost::boost shc::shc SQLite::SQLite3 Threads::Threads shc::io shc::fdd_io TBB::tbb
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# schemas/results.sql is the one source of the results schema: embedded verbatim into the library.
set(SHC_RESULTS_SQL_FILE ${PROJECT_SOURCE_DIR}/schemas/results.sql)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SHC_RESULTS_SQL_FILE})
file(READ ${SHC_RESULTS_SQL_FILE} SHC_RESULTS_SQL)
configure_file(results_schema.h.in ${PROJECT_BINARY_DIR}/generated/engine/campaign/results_schema.h @ONLY)

# The MPI driver (shc campaign run --mpi): a separate library, so only it and shc see MPI.
if(SHC_WITH_MPI)
  shc_add_library(campaign_mpi
    SOURCES mpi_runner.cc
    DEPS shc::campaign TBB::tbb
    PRIVATE_DEPS MPI::MPI_C)
endif()
