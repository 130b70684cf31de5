shc_add_library(fdd
  SOURCES simplified_model.cc ekf.cc detector.cc identification.cc isolation.cc diagnoser.cc
          fdd_flight.cc lnn_training.cc hover_lqr.cc
          joint_ekf.cc health_band.cc joint_diagnoser.cc joint_flight.cc
  DEPS shc::model shc::common Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres shc::control)
