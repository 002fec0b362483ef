# Benchmarks: built with the project, run by `make bench` (bench/run.sh), never by ctest.
add_executable(bench_xyz bench_xyz.c)
target_link_libraries(bench_xyz PRIVATE gw_core m)
set_target_properties(bench_xyz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# each stage brings its own benchmark when it is part of the build
if(TARGET gw_analyze)
  include(${CMAKE_SOURCE_DIR}/analyze/bench.cmake)
endif()
if(TARGET gw_sim)
  add_executable(bench_sim bench_sim.c)
  target_link_libraries(bench_sim PRIVATE gw_sim m)
  set_target_properties(bench_sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()
if(TARGET gw_order)
  add_executable(bench_order bench_order.c)
  target_link_libraries(bench_order PRIVATE gw_order gw_core m)
  set_target_properties(bench_order PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()
