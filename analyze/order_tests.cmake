# Analysis II tests, included from tests/CMakeLists.txt (gw_add_test builds tests/<name>.c).
gw_add_test(test_voronoi LIBS gw_order)
gw_add_test(test_order LIBS gw_order)
gw_add_test(test_layers LIBS gw_order)

# the independent cross-check: voro++'s library (Debian voro++-dev) on the same packing.
# Without it test_voronoi is still built, and its voro++ comparison fails (never skips).
find_path(GW_VORO_INCLUDE voro++/voro++.hh)
find_library(GW_VORO_LIB voro++)
if(NOT GW_VORO_INCLUDE OR NOT GW_VORO_LIB)
  message(WARNING "voro++ (Debian voro++-dev) not found: test_voronoi will fail; run make deps")
else()
  target_sources(test_voronoi PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../tests/voro_ref.cpp)
  target_include_directories(test_voronoi SYSTEM PRIVATE ${GW_VORO_INCLUDE}/voro++)
  target_link_libraries(test_voronoi PRIVATE ${GW_VORO_LIB})
  target_compile_definitions(test_voronoi PRIVATE GW_HAVE_VORO)
endif()

# the two subcommands end to end (needs them wired into `granwave analyze`)
add_test(NAME cli_order
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/order/cli_order_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(cli_order PROPERTIES TIMEOUT 300)
add_test(NAME cli_layers
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/order/cli_layers_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(cli_layers PROPERTIES TIMEOUT 300)
