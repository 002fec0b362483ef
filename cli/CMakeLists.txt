# granwave, the program: one subcommand per stage over the stage libraries.
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

add_executable(granwave
  main.c opts.c source.c cmd_info.c cmd_convert.c
  cmd_sim.c sim_run.c sim_sweep.c ranks.c
  cmd_analyze.c cmd_analyze_front.c cmd_analyze_fit.c cmd_plot.c
  order_cli.c cmd_voronoi.c cmd_order.c
  cmd_render.c
  cmd_figure.c figure_run.c figure_params.c figure_scene.c)
target_link_libraries(granwave PRIVATE gw_sim gw_order gw_analyze gw_render gw_core
                      PkgConfig::CJSON PkgConfig::INIH
                      MPI::MPI_C) # cli/ranks.c, the only user of mpi.h
set_target_properties(granwave PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
