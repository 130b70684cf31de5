add_library(shc_fdd_test_support STATIC fdd_test_support.cc)
target_link_libraries(shc_fdd_test_support PUBLIC shc::fdd shc::control shc_test_support)
shc_target_defaults(shc_fdd_test_support)

shc_add_test(fdd_ekf_test SOURCES ekf_test.cc DEPS shc_fdd_test_support LABELS unit)
shc_add_test(fdd_detector_test SOURCES detector_test.cc DEPS shc::fdd LABELS unit)
shc_add_test(fdd_identification_test SOURCES identification_test.cc DEPS shc_fdd_test_support LABELS unit)
shc_add_test(fdd_no_allocation_test SOURCES no_allocation_test.cc DEPS shc_fdd_test_support LABELS unit)
shc_add_test(fdd_lnn_training_test SOURCES lnn_training_test.cc DEPS shc_fdd_test_support LABELS unit)
shc_add_test(fdd_statistical_test SOURCES statistical_test.cc DEPS shc_fdd_test_support
             LABELS statistical TIMEOUT 600)
shc_add_test(fdd_scenario_test SOURCES scenario_test.cc DEPS shc_fdd_test_support LABELS scenario)
shc_add_test(fdd_joint_ekf_test SOURCES joint_ekf_test.cc DEPS shc_fdd_test_support LABELS unit)
shc_add_test(fdd_joint_statistical_test SOURCES joint_statistical_test.cc DEPS shc_fdd_test_support
             LABELS statistical TIMEOUT 300)
