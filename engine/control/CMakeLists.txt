shc_add_library(control
  SOURCES dare.cc lmi.cc csdp_backend.cc anti_windup.cc
  DEPS shc::common Eigen3::Eigen
  PRIVATE_DEPS shc::csdp shc::slicot)
