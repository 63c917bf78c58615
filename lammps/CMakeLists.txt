# wetjam — the LAMMPS side: pair style wet/capillary, fix wet/bridges, the wetlmp driver.
#
#   cmake -S lammps -B build/lammps && cmake --build build/lammps && ctest --test-dir build/lammps
cmake_minimum_required(VERSION 3.16)
project(wetjam_lammps LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Debian's liblammps-dev (LAMMPS 29 Sep 2021 update 2, packaged as 20220106)
find_package(LAMMPS REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The build folder is a product: keep it out of git whatever the root .gitignore says.
file(WRITE "${CMAKE_BINARY_DIR}/.gitignore" "*\n")

# Headers that liblammps-dev needs but does not ship, from Debian's source package.
set(WETJAM_LAMMPS_HEADERS "${CMAKE_CURRENT_SOURCE_DIR}/../build/lammps-headers"
    CACHE PATH "Folder with the LAMMPS headers missing from liblammps-dev")
if(NOT EXISTS "${WETJAM_LAMMPS_HEADERS}/fmt/format.h" OR
   NOT EXISTS "${WETJAM_LAMMPS_HEADERS}/neigh_request.h" OR
   NOT EXISTS "${WETJAM_LAMMPS_HEADERS}/atom_vec.h")
  message(STATUS "Fetching LAMMPS headers into ${WETJAM_LAMMPS_HEADERS}")
  execute_process(
    COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/cmake/fetch-lammps-headers.sh" "${WETJAM_LAMMPS_HEADERS}"
    RESULT_VARIABLE fetch_result)
  if(NOT fetch_result EQUAL 0)
    message(FATAL_ERROR "Could not fetch the LAMMPS headers; run scripts/setup-lammps.sh")
  endif()
endif()

add_library(wetjam_lammps SHARED
  src/pair_wet_capillary.cpp
  src/fix_wet_bridges.cpp
  src/fix_wet_shear.cpp
  src/wetjam_lammps.cpp)
target_include_directories(wetjam_lammps
  PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src" "${CMAKE_CURRENT_SOURCE_DIR}"
  PRIVATE "${WETJAM_LAMMPS_HEADERS}")
# the installed headers come first; the fetched ones fill the gaps
target_include_directories(wetjam_lammps SYSTEM PUBLIC "${WETJAM_LAMMPS_HEADERS}")
target_link_libraries(wetjam_lammps PUBLIC LAMMPS::lammps MPI::MPI_CXX)
target_compile_options(wetjam_lammps PRIVATE -Wall -Wextra)

add_executable(wetlmp src/wetlmp.cpp)
target_link_libraries(wetlmp PRIVATE wetjam_lammps)

# Unit check of lammps/wet_law.h on its own (no LAMMPS)
add_executable(wet_law_check tests/wet_law_check.cpp)
target_include_directories(wet_law_check PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")

enable_testing()
include(tests/tests.cmake)
