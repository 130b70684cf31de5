# Helpers that give every project target the same language level, warnings and sanitizers.

set(SHC_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
                      -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough)
# GCC 12 reports false -Wrestrict / -Wnull-dereference positives inside libstdc++'s std::string
# (GCC bugs 105329, 105651) at -O2; they are not in project code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND SHC_WARNING_FLAGS -Wno-restrict)
endif()
if(SHC_WARNINGS_AS_ERRORS)
  list(APPEND SHC_WARNING_FLAGS -Werror)
endif()

function(shc_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE ${SHC_WARNING_FLAGS})
  if(SHC_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${SHC_SANITIZE} -fno-omit-frame-pointer)
    # GCC 12's flow analysis is changed by the sanitizers' instrumentation and reports false
    # -Wmaybe-uninitialized inside libstdc++ (std::regex's std::function states at -O1); the
    # plain build keeps the warning.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
    target_link_options(${target} PUBLIC -fsanitize=${SHC_SANITIZE})
  endif()
endfunction()

# shc_add_library(<module> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# Creates shc_<module> with the alias shc::<module>; headers are included as "engine/<module>/x.h".
function(shc_add_library module)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(shc_${module} ${ARG_SOURCES})
  add_library(shc::${module} ALIAS shc_${module})
  target_include_directories(shc_${module} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(shc_${module} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  shc_target_defaults(shc_${module})
endfunction()

# shc_add_test(<name> SOURCES ... DEPS ... [LABELS unit|property|statistical|scenario|cli] [TIMEOUT s])
function(shc_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE SHC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             SHC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  shc_target_defaults(${name})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  # One OpenBLAS thread, as the CLI runs it (CMakeLists.txt, docs/lmi.md §"Determinism").
  set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
                       ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
endfunction()
