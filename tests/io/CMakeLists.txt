shc_add_test(io_toml_limits_test SOURCES toml_limits_test.cc DEPS shc::io LABELS unit)
