# File formats and file safety at the boundary: strict TOML reading, atomic writes,
# output-target checks, the writer lock and read-only SQLite opening. Not a numerical module.
shc_add_library(io
  SOURCES toml_reader.cc atomic_file.cc output_path.cc writer_lock.cc read_only_database.cc utc_time.cc
  DEPS shc::common tomlplusplus::tomlplusplus SQLite::SQLite3)
