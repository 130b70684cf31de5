add_executable(shc main.cc cli_common.cc model_commands.cc synth_commands.cc)
target_link_libraries(shc PRIVATE shc::control shc::planning shc::io shc::model shc::common CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(shc PRIVATE SHC_DATA_DIR="${PROJECT_SOURCE_DIR}")
shc_target_defaults(shc)
