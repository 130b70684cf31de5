shc_add_test(common_random_test SOURCES random_test.cc DEPS shc::common Boost::boost LABELS unit)
