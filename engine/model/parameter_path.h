#pragma once
/// @file
/// Model parameters by their dotted names ("body.mass_kg", "main_rotor.lift_slope_per_rad"): the
/// names of the model file (section.key), found through the same `Visit` lists that load it, so
/// every numeric field is addressable with its Range and nothing is listed twice.
///
/// Only scalar numeric fields (`Field`) are addressable: tables, flags and integers are not
/// numbers one can disperse. Thread-safety: pure functions of their arguments.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/model/parameters.h"

namespace shc::model {

/// A scalar parameter of a HeliParameters object.
struct ParameterRef {
  std::string name;      ///< dotted name
  double* value = nullptr;
  Range range;
};

/// The field `dotted_name` of `params`, or nullopt when no `Field` of that name exists.
std::optional<ParameterRef> FindParameter(HeliParameters* params, std::string_view dotted_name);
/// Every scalar field, in Visit order.
std::vector<ParameterRef> ScalarParameters(HeliParameters* params);
// The range rules live with Range (engine/common/range.h); model::InRange is the same function.
using shc::DescribeRange;
using shc::InRange;

}  // namespace shc::model
