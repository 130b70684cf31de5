# File formats at the boundary: strict TOML reading, model files. Not a numerical module.
shc_add_library(io
  SOURCES toml_reader.cc model_file.cc atomic_file.cc
  DEPS shc::model shc::common tomlplusplus::tomlplusplus)
