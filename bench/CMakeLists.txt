# Google Benchmark programs: build/bench/shc_<name>; figures in docs/PERFORMANCE.md.
function(shc_add_bench name)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cc)
    add_executable(shc_${name} ${name}.cc)
    target_link_libraries(shc_${name} PRIVATE ${ARGN} benchmark::benchmark)
    shc_target_defaults(shc_${name})
  endif()
endfunction()
shc_add_bench(model_bench shc::model)
shc_add_bench(fdd_bench shc::fdd)
shc_add_bench(control_bench shc::planning shc::control shc::model)
shc_add_bench(flight_bench shc::shc)

# Report benchmark (plain timed program, no Google Benchmark harness: one run of a multi-second job).
if(TARGET shc::report AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/report_bench.cc)
  add_executable(shc_report_bench report_bench.cc)
  target_link_libraries(shc_report_bench PRIVATE shc::report shc::campaign SQLite::SQLite3)
  target_include_directories(shc_report_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(shc_report_bench PRIVATE SHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  shc_target_defaults(shc_report_bench)
endif()

# Merge benchmark (plain timed program): shard databases of a 10^5-flight campaign merged into one
# (docs/SCALING.md).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/merge_bench.cc)
  add_executable(shc_merge_bench merge_bench.cc)
  target_link_libraries(shc_merge_bench PRIVATE shc::campaign)
  shc_target_defaults(shc_merge_bench)
endif()
