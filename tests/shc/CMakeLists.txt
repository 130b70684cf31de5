shc_add_test(shc_flight_test SOURCES flight_test.cc DEPS shc::shc shc_test_support LABELS scenario)
shc_add_test(shc_world_test SOURCES world_test.cc DEPS shc::shc shc_test_support LABELS scenario)
shc_add_test(shc_safety_monitor_test SOURCES safety_monitor_test.cc DEPS shc::shc LABELS unit)
shc_add_test(shc_components_test SOURCES components_test.cc DEPS shc::shc shc::campaign shc_test_support
             LABELS scenario)
shc_add_test(shc_user_component_test SOURCES user_component_test.cc DEPS shc::shc shc::campaign shc_test_support
             LABELS scenario)
shc_add_test(shc_safety_monitor_no_allocation_test SOURCES safety_monitor_no_allocation_test.cc DEPS shc::shc shc_test_support LABELS unit)
shc_add_test(shc_legs_test SOURCES legs_test.cc DEPS shc::shc LABELS unit)
