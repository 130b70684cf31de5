shc_add_test(fdd_io_lnn_weights_file_test SOURCES lnn_weights_file_test.cc DEPS shc::fdd_io shc_test_support LABELS unit)
shc_add_test(fdd_io_lnn_training_spec_test SOURCES lnn_training_spec_test.cc DEPS shc::fdd_io shc_test_support LABELS unit)
