shc_add_test(analysis_intervals_test SOURCES intervals_test.cc DEPS shc::stats LABELS unit)
shc_add_test(analysis_quantiles_test SOURCES quantiles_test.cc DEPS shc::stats LABELS unit)
shc_add_test(analysis_paired_test SOURCES paired_test.cc DEPS shc::stats LABELS unit)
shc_add_test(analysis_curves_test SOURCES curves_test.cc DEPS shc::stats LABELS unit)
