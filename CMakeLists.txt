cmake_minimum_required(VERSION 3.22)
project(shc VERSION 0.1.0 LANGUAGES C CXX)

# ---- options -------------------------------------------------------------------------------
option(SHC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SHC_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SHC_WARNINGS_AS_ERRORS "Treat warnings in project code as errors" ON)
set(SHC_SANITIZE "" CACHE STRING "Sanitizers for project code, e.g. address,undefined (empty: none)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ---- dependencies: Debian packages only, nothing downloaded ----------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(NLopt REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)            # header-only parts: Random (Sobol), Math (intervals)
find_package(Threads REQUIRED)
# BLAS and LAPACK: OpenBLAS, pthreads flavour (libopenblas-pthread-dev), linked by full path from its
# own directory; scripts/setup points the system's libblas.so.3 / liblapack.so.3 (which Ceres and
# CSDP load) at the same flavour, so one OpenBLAS serves the whole process, run with one thread
# (the CLI sets it; tests get OPENBLAS_NUM_THREADS=1). Not ATLAS: the same LMI came out different
# in the 9th digit from one process to the next (its kernels depend on operand alignment). Not the
# serial flavour: Debian builds it without locking, and concurrent calls from the TBB workers
# (SLICOT's DARE in two flights at once) corrupted results. docs/lmi.md §"Determinism".
find_library(SHC_OPENBLAS openblas
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-pthread /usr/lib/openblas-pthread
             NO_DEFAULT_PATH)
if(NOT SHC_OPENBLAS)
  message(FATAL_ERROR "OpenBLAS (pthreads) not found: install libopenblas-pthread-dev (scripts/setup)")
endif()
add_library(shc_dep_lapack INTERFACE)
target_link_libraries(shc_dep_lapack INTERFACE ${SHC_OPENBLAS})
add_library(shc::lapack ALIAS shc_dep_lapack)
include(cmake/ShcDependencies.cmake)         # CSDP, SLICOT, Random123 (no CMake configs shipped)
# Optional: OpenMPI for `shc campaign run --mpi` (docs/SCALING.md); without it the rest builds.
find_package(MPI COMPONENTS C QUIET)
option(SHC_WITH_MPI "Build the MPI campaign driver (shc campaign run --mpi)" ${MPI_C_FOUND})
if(SHC_WITH_MPI AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "SHC_WITH_MPI=ON but no MPI (C) was found: install libopenmpi-dev or pass -DSHC_WITH_MPI=OFF")
endif()

# ---- project-wide settings -----------------------------------------------------------------
include(cmake/ShcTargets.cmake)

execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE SHC_GIT_SHA OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT SHC_GIT_SHA)
  set(SHC_GIT_SHA "unknown")
endif()

add_subdirectory(engine)
add_subdirectory(analysis)

if(SHC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SHC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
