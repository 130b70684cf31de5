#pragma once
/// @file
/// Canonical text of a parameter struct ("section.key = value" lines, values printed with 17
/// significant digits) and its 64-bit FNV-1a hash. Two parameter sets have the same hash exactly
/// when every field has the same value; the hash identifies the model in databases and weight
/// files.

#include <cstdint>
#include <string>

#include "engine/model/parameters.h"

namespace shc::model {

std::string CanonicalText(const HeliParameters& params);
/// FNV-1a 64 of CanonicalText, as 16 lowercase hex digits.
std::string ModelHash(const HeliParameters& params);

}  // namespace shc::model
