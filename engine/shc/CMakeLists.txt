shc_add_library(shc
  SOURCES flight_record.cc
  DEPS shc::common)
