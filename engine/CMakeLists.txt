configure_file(common/version.h.in ${PROJECT_BINARY_DIR}/generated/engine/common/version.h @ONLY)
# Dependency order (docs/design.md §2): the module graph in README.md, checked by tests/docs/module_graph_test.cc.
foreach(module common model fdd fdd_io control planning shc io model_io campaign cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
