# gw_analyze: layer densities, bulk measures, ensembles, fronts, fits, the wave model, plots.
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)

add_library(gw_analyze STATIC
  profile.c bulk.c stats.c nls.c step.c front.c fit.c model.c table.c plot.c)
target_include_directories(gw_analyze PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_analyze PUBLIC gw_core PkgConfig::GSL PkgConfig::CJSON
                      PRIVATE PkgConfig::PLPLOT m)
