shc_add_library(campaign
  SOURCES
    dispersion.cc
    design.cc
    spec.cc
    record_json.cc
  DEPS shc::common Boost::boost shc::shc shc::io
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
