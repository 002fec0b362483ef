# granwave, the program: one subcommand per stage over the stage libraries.
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

# gw_scene: render's scene files (INI, libinih) and the trajectories their panels read, over
# gw_render; a library of its own so the render tests and the scene fuzzer can link it.
add_library(gw_scene STATIC scene.c scene_keys.c scene_frames.c)
target_include_directories(gw_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_scene PUBLIC gw_render gw_core PRIVATE PkgConfig::INIH)

add_executable(granwave
  main.c opts.c source.c frames.c cmd_info.c cmd_convert.c
  cmd_sim.c sim_run.c sim_sweep.c sweep_table.c ranks.c
  cmd_analyze.c cmd_analyze_front.c cmd_analyze_fit.c cmd_plot.c
  order_cli.c cmd_voronoi.c cmd_order.c
  cmd_render.c
  cmd_figure.c figure_run.c figure_params.c figure_scene.c
  ${CMAKE_CURRENT_BINARY_DIR}/figure_builtin.c)
target_include_directories(granwave PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(granwave PRIVATE gw_scene gw_sim gw_order gw_analyze gw_render gw_core
                      PkgConfig::CJSON PkgConfig::INIH ${CMAKE_DL_LIBS})
# cli/ranks.c, the only user of mpi.h, loads libmpi under a launcher only: its headers, not
# the library, and the soname of the library found (libmpi.so.40 for Open MPI 4)
target_include_directories(granwave SYSTEM PRIVATE ${MPI_C_INCLUDE_DIRS})
target_compile_definitions(granwave PRIVATE ${MPI_C_COMPILE_DEFINITIONS})
get_filename_component(gw_mpi_real "${MPI_mpi_LIBRARY}" REALPATH)
get_filename_component(gw_mpi_real "${gw_mpi_real}" NAME)
if(gw_mpi_real MATCHES "^(libmpi\\.so\\.[0-9]+)")
  set_source_files_properties(ranks.c PROPERTIES COMPILE_DEFINITIONS GW_MPI_SONAME="${CMAKE_MATCH_1}")
endif()
set_target_properties(granwave PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# the figures' stages.ini and params.ini, built in (figure_builtin.c): `granwave figure`
# runs the same without samples/ at hand
set(GW_SAMPLE_FILES fig1-3/params.ini fig1-3/stages.ini fig4/params.ini fig4/stages.ini
    fig5/stages.ini front/params.ini front/stages.ini)
list(TRANSFORM GW_SAMPLE_FILES PREPEND ${PROJECT_SOURCE_DIR}/samples/ OUTPUT_VARIABLE gw_sample_paths)
string(REPLACE ";" "," gw_sample_list "${GW_SAMPLE_FILES}")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/figure_builtin.c
  COMMAND ${CMAKE_COMMAND} -DSAMPLES=${PROJECT_SOURCE_DIR}/samples -DFILES=${gw_sample_list}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/figure_builtin.c
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_samples.cmake
  DEPENDS ${gw_sample_paths} ${CMAKE_CURRENT_SOURCE_DIR}/embed_samples.cmake
  COMMENT "Building the samples' stages.ini and params.ini into granwave" VERBATIM)
