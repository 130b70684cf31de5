# File formats of the FDD: the LNN weights file (schemas/lnn-weights.schema.json) and the LNN
# training spec (campaigns/lnn/*.toml). engine/fdd itself does no I/O.
shc_add_library(fdd_io
  SOURCES lnn_weights_file.cc lnn_training_spec.cc
  DEPS shc::fdd shc::io shc::common nlohmann_json::nlohmann_json)
