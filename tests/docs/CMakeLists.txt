# Repository checks: docs/ is self-contained and every citation of a docs page resolves
# (docs_links_test); includes and CMake links follow the README's module graph (module_graph_test).
shc_add_test(docs_links_test SOURCES docs_links_test.cc DEPS shc_test_support LABELS unit TIMEOUT 60)
shc_add_test(module_graph_test SOURCES module_graph_test.cc DEPS shc_test_support LABELS unit TIMEOUT 60)
# No function of engine/ or analysis/ is longer than 120 lines (style.md: one screen).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME function_lengths_test COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/function_lengths --max 120)
set_tests_properties(function_lengths_test PROPERTIES LABELS unit TIMEOUT 60)
