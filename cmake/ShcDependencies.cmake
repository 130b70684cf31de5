# Imported targets for the Debian packages that ship no CMake config of their own.

# CSDP (libsdp-dev): C library, headers in /usr/include/csdp.
find_path(CSDP_INCLUDE_DIR declarations.h PATH_SUFFIXES csdp REQUIRED)
find_library(CSDP_LIBRARY sdp REQUIRED)
add_library(shc_dep_csdp INTERFACE)
target_include_directories(shc_dep_csdp SYSTEM INTERFACE ${CSDP_INCLUDE_DIR})
target_link_libraries(shc_dep_csdp INTERFACE ${CSDP_LIBRARY} shc::lapack m)
target_compile_definitions(shc_dep_csdp INTERFACE NOSHORTS)
add_library(shc::csdp ALIAS shc_dep_csdp)

# SLICOT (libslicot-dev): Fortran routines (SB02OD for the DARE).
find_library(SLICOT_LIBRARY slicot REQUIRED)
add_library(shc_dep_slicot INTERFACE)
target_link_libraries(shc_dep_slicot INTERFACE ${SLICOT_LIBRARY} shc::lapack)
add_library(shc::slicot ALIAS shc_dep_slicot)

# Random123 (librandom123-dev): header-only counter-based generators.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
add_library(shc_dep_random123 INTERFACE)
target_include_directories(shc_dep_random123 SYSTEM INTERFACE ${RANDOM123_INCLUDE_DIR})
add_library(shc::random123 ALIAS shc_dep_random123)
