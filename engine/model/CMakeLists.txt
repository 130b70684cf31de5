shc_add_library(model
  SOURCES parameters.cc canonical.cc state.cc mixing.cc airframe.cc actuators.cc plant.cc sensors.cc trim.cc
          turbulence.cc parameter_path.cc
          linearize.cc
  DEPS shc::common Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres)
