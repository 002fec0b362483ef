# gw_order: Voronoi cells through CGAL (the one C++ file, behind gw_order.h), neighbour
# bonds, bond-orientational order, structure classes and the crystalline front.  It builds
# on gw_analyze (whose smooth-step fit the fronts reuse).
# Debian: libcgal-dev libgmp-dev libmpfr-dev.
find_package(CGAL QUIET)

add_library(gw_order STATIC
  fields.c
  voronoi_cgal.cpp
  bonds.c
  order.c
  classes.c
  layers.c
  layer_order.c)
target_include_directories(gw_order PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(gw_order PUBLIC gw_analyze gw_core PkgConfig::GSL PRIVATE m Threads::Threads)
if(TARGET CGAL::CGAL)
  # PRIVATE: CGAL's -frounding-math and includes stay on the shim
  target_link_libraries(gw_order PRIVATE CGAL::CGAL)
else()
  # CGAL >= 5 is header-only: plain includes plus GMP and MPFR
  find_path(GW_CGAL_INCLUDE CGAL/Delaunay_triangulation_3.h REQUIRED)
  find_library(GW_GMP_LIB gmp REQUIRED)
  find_library(GW_MPFR_LIB mpfr REQUIRED)
  target_include_directories(gw_order SYSTEM PRIVATE ${GW_CGAL_INCLUDE})
  target_link_libraries(gw_order PRIVATE ${GW_MPFR_LIB} ${GW_GMP_LIB})
  set_source_files_properties(voronoi_cgal.cpp
                              PROPERTIES COMPILE_OPTIONS -frounding-math)
endif()
