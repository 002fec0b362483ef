# Benchmarks: built with the project, run by `make bench` (bench/run.sh), never by ctest.
add_executable(bench_xyz bench_xyz.c)
target_link_libraries(bench_xyz PRIVATE gw_core m)
set_target_properties(bench_xyz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(bench_analyze bench_analyze.c)
target_link_libraries(bench_analyze PRIVATE gw_analyze m)
add_executable(bench_sim bench_sim.c)
target_link_libraries(bench_sim PRIVATE gw_sim m)
add_executable(bench_mc bench_mc.c)
target_link_libraries(bench_mc PRIVATE gw_sim m)
add_executable(bench_order bench_order.c)
target_link_libraries(bench_order PRIVATE gw_order gw_core m)
add_executable(bench_render bench_render.c)
target_link_libraries(bench_render PRIVATE gw_scene gw_render gw_core m)
set_target_properties(bench_analyze bench_sim bench_mc bench_order bench_render
                      PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
