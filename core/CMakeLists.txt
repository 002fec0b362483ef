configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/gw_version.h @ONLY)

add_library(gw_core STATIC
  error.c frame.c box.c numbers.c linereader.c xyz.c lammps.c reader.c
  afile.c select.c cells.c grid.c pool.c rng.c progress.c)
target_include_directories(gw_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gw_core PUBLIC PkgConfig::GSL Threads::Threads m)
