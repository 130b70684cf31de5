shc_add_library(planning
  SOURCES ellipsoid.cc path.cc isbp.cc evaluator.cc
  DEPS shc::control shc::model shc::common NLopt::nlopt)
