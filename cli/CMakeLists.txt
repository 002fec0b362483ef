# granwave, the program: one subcommand per stage over the stage libraries.
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

# gw_scene: render's scene files (INI, libinih) and the trajectories their panels read, over
# gw_render; a library of its own so the render tests and the scene fuzzer can link it.
add_library(gw_scene STATIC scene.c scene_keys.c scene_frames.c)
target_include_directories(gw_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_scene PUBLIC gw_render gw_core PRIVATE PkgConfig::INIH)

add_executable(granwave
  main.c opts.c source.c cmd_info.c cmd_convert.c
  cmd_sim.c sim_run.c
  cmd_analyze.c cmd_analyze_front.c cmd_analyze_fit.c cmd_plot.c
  order_cli.c cmd_voronoi.c cmd_order.c
  cmd_render.c
  cmd_figure.c figure_run.c figure_params.c figure_scene.c)
target_link_libraries(granwave PRIVATE gw_scene gw_sim gw_order gw_analyze gw_render gw_core
                      PkgConfig::CJSON PkgConfig::INIH)
set_target_properties(granwave PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
