shc_add_library(common
  SOURCES result.cc random.cc hash.cc schema_version.cc
  DEPS Eigen3::Eigen shc::random123)
