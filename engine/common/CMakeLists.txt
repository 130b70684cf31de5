shc_add_library(common
  SOURCES result.cc random.cc hash.cc
  DEPS Eigen3::Eigen shc::random123)
