shc_add_library(common
  SOURCES result.cc random.cc hash.cc schema_version.cc range.cc
  DEPS Eigen3::Eigen shc::random123)

# schemas/results.sql is the one source of the results schema, embedded verbatim: the store creates
# databases with it and the report checks them against it.
set(SHC_RESULTS_SQL_FILE ${PROJECT_SOURCE_DIR}/schemas/results.sql)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SHC_RESULTS_SQL_FILE})
file(READ ${SHC_RESULTS_SQL_FILE} SHC_RESULTS_SQL)
configure_file(results_schema.h.in ${PROJECT_BINARY_DIR}/generated/engine/common/results_schema.h @ONLY)
