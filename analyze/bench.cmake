# Analysis I benchmark; bench/CMakeLists.txt includes this when gw_analyze is built.
add_executable(bench_analyze ${CMAKE_SOURCE_DIR}/bench/bench_analyze.c)
target_link_libraries(bench_analyze PRIVATE gw_analyze m)
set_target_properties(bench_analyze PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
