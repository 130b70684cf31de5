if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/stats/CMakeLists.txt)
  add_subdirectory(stats)
endif()
