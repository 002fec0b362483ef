cmake_minimum_required(VERSION 3.18)
project(granwave VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GW_WERROR "Treat warnings as errors" ON)
option(GW_LTO "Link-time optimisation in Release builds" ON)

# The simulator's inner loops call across files (contacts.c into geometry.c); link-time
# optimisation inlines those calls: 4 % fewer instructions, the same output (bench/RESULTS.md).
if(GW_LTO AND CMAKE_BUILD_TYPE STREQUAL "Release")
  include(CheckIPOSupported)
  check_ipo_supported(RESULT GW_IPO_OK OUTPUT GW_IPO_WHY LANGUAGES C CXX)
  if(GW_IPO_OK)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
  else()
    message(STATUS "granwave: no link-time optimisation (${GW_IPO_WHY})")
  endif()
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wstrict-aliasing -Wformat=2)
if(GW_WERROR)
  add_compile_options(-Werror)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(GW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
# a sanitizer (Debug) build is a choice, not a mistake for CGAL to warn about
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
# ensembles across processes and nodes (docs/MPI.md); also gives MPIEXEC_EXECUTABLE to the tests
find_package(MPI REQUIRED COMPONENTS C)

# the libraries go into the Python extension module too (python/), which needs them PIC;
# without semantic interposition PIC code calls and inlines as freely as the executable's
if(NOT DEFINED CMAKE_POSITION_INDEPENDENT_CODE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()
add_compile_options(-fno-semantic-interposition)
# the system interpreter (Debian's python3 with numpy, cffi, ASE), not one earlier on PATH
find_program(GW_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)

enable_testing()

# the libraries, each on the ones before it: core <- sim, analyze <- order; core <- render
foreach(lib core sim analyze order render)
  add_subdirectory(${lib})
endforeach()
add_subdirectory(cli)
add_subdirectory(python)
add_subdirectory(tests)
add_subdirectory(tests/fuzz)
add_subdirectory(bench)
