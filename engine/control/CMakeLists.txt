shc_add_library(control
  SOURCES dare.cc lmi.cc csdp_backend.cc anti_windup.cc helicopter_synthesis.cc
          controller_library.cc
  DEPS shc::model shc::common Eigen3::Eigen
  PRIVATE_DEPS shc::csdp shc::slicot nlohmann_json::nlohmann_json)
