shc_add_library(shc
  SOURCES flight_record.cc legs.cc diagnosis.cc reconfiguration.cc planner.cc components.cc flight.cc safety_monitor.cc world.cc
  DEPS shc::fdd shc::planning shc::control shc::model shc::common)
