# gw_sim: initial packings, the shake cycle, protocols, ensembles, checkpoints.
find_package(Threads REQUIRED)
add_library(gw_sim STATIC
  geometry.c state.c contacts.c recompress.c sequential.c verlet.c dormant.c deposit.c shake.c protocol.c checkpoint.c ensemble.c run.c)
target_include_directories(gw_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gw_sim PUBLIC gw_core Threads::Threads m)
