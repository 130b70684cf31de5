#include "engine/shc/flight_record.h"

namespace shc {

const char* FlightOutcomeName(FlightOutcome outcome) { return NameIn(kFlightOutcomeNames, outcome); }

std::optional<FlightOutcome> FlightOutcomeFromName(std::string_view name) {
  return FromNameIn(kFlightOutcomeNames, name);
}

}  // namespace shc
