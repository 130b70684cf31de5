shc_add_test(control_dare_test SOURCES dare_test.cc DEPS shc::control LABELS unit)
shc_add_test(control_lmi_test SOURCES lmi_test.cc DEPS shc::control LABELS unit)
shc_add_test(control_anti_windup_test SOURCES anti_windup_test.cc DEPS shc::control LABELS unit)
