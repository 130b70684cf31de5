# The helicopter model file (campaigns/models/*.toml): model::HeliParameters read strictly through
# their Visit lists with io::StrictTomlReader, and written back. Not a numerical module.
shc_add_library(model_io
  SOURCES model_file.cc
  DEPS shc::model shc::io shc::common tomlplusplus::tomlplusplus)
