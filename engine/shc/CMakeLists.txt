shc_add_library(shc
  SOURCES flight_record.cc flight.cc safety_monitor.cc world.cc
  DEPS shc::fdd shc::planning shc::control shc::model shc::common)
