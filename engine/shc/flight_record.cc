#include "engine/shc/flight_record.h"

namespace shc {

const char* FlightOutcomeName(FlightOutcome outcome) {
  switch (outcome) {
    case FlightOutcome::kReachedGoal: return "reached_goal";
    case FlightOutcome::kCollision: return "collision";
    case FlightOutcome::kLostControl: return "lost_control";
    case FlightOutcome::kSaturatedUnrecovered: return "saturated_unrecovered";
    case FlightOutcome::kTimeout: return "timeout";
    case FlightOutcome::kInfeasibleSynthesis: return "infeasible_synthesis";
    case FlightOutcome::kError: return "error";
  }
  return "?";
}

bool FlightOutcomeFromName(const std::string& name, FlightOutcome* outcome) {
  for (int i = 0; i <= static_cast<int>(FlightOutcome::kError); ++i) {
    const auto o = static_cast<FlightOutcome>(i);
    if (name == FlightOutcomeName(o)) {
      *outcome = o;
      return true;
    }
  }
  return false;
}

}  // namespace shc
