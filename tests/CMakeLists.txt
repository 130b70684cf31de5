add_library(shc_test_support INTERFACE)
target_include_directories(shc_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(shc_test_support INTERFACE Eigen3::Eigen)

# shc_add_cli_test(name <shc_add_test arguments>): a test that runs the built shc binary; SHC_CLI
# is its path and shc is built first.
function(shc_add_cli_test name)
  shc_add_test(${name} ${ARGN})
  target_compile_definitions(${name} PRIVATE SHC_CLI="$<TARGET_FILE:shc>")
  add_dependencies(${name} shc)
endfunction()

foreach(dir common io model fdd fdd_io control planning shc campaign analysis cli scenario slurm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

add_subdirectory(docs)  # repository checks: docs citations and the module graph
