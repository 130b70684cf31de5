shc_add_test(planning_isbp_test SOURCES isbp_test.cc DEPS shc::planning shc_test_support LABELS unit)
shc_add_test(planning_ellipsoid_test SOURCES ellipsoid_test.cc DEPS shc::planning shc_test_support LABELS unit)
shc_add_test(planning_evaluator_test SOURCES evaluator_test.cc DEPS shc::planning shc_test_support LABELS unit)
