shc_add_library(stats
  SOURCES intervals.cc quantiles.cc paired.cc curves.cc rate.cc confidence_sequence.cc weighted.cc
  DEPS shc::common Boost::boost)
