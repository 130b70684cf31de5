shc_add_library(campaign
  SOURCES
    dispersion.cc
    design.cc
  DEPS shc::common Boost::boost)
