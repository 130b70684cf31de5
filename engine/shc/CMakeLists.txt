shc_add_library(shc
  SOURCES flight_record.cc flight.cc
  DEPS shc::fdd shc::control shc::model shc::common)
