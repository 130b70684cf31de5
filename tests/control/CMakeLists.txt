shc_add_test(control_dare_test SOURCES dare_test.cc DEPS shc::control LABELS unit)
