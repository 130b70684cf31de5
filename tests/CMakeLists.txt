add_library(shc_test_support INTERFACE)
target_include_directories(shc_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(shc_test_support INTERFACE Eigen3::Eigen)
foreach(dir common io model fdd fdd_io control planning shc campaign analysis cli scenario slurm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

add_subdirectory(docs)  # repository checks: docs citations and the module graph
