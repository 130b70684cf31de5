shc_add_test(planning_isbp_test SOURCES isbp_test.cc DEPS shc::planning shc_test_support LABELS unit)
