shc_add_library(campaign
  SOURCES
    dispersion.cc
    design.cc
    store.cc
    flight_row.cc
    batch_writer.cc
    spec.cc
    spec_fields.cc
    arm_spec.cc
    runner.cc
    record_json.cc
    stopping.cc
    adaptive_spec.cc
    search.cc
    search_flights.cc
    search_run.cc
  DEPS shc::common Boost::boost shc::shc SQLite::SQLite3 Threads::Threads shc::io shc::model_io shc::fdd_io TBB::tbb NLopt::nlopt
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# The MPI driver (shc campaign run --mpi): a separate library, so only it and shc see MPI.
if(SHC_WITH_MPI)
  shc_add_library(campaign_mpi
    SOURCES mpi_runner.cc
    DEPS shc::campaign TBB::tbb
    PRIVATE_DEPS MPI::MPI_C)
endif()
