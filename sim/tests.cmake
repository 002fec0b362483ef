# sim tests, included by tests/CMakeLists.txt when gw_sim is part of the build.
gw_add_test(test_sim_geometry LIBS gw_sim)
gw_add_test(test_sim LIBS gw_sim)
gw_add_test(test_sim_mc LIBS gw_sim)
gw_add_test(test_sim_mem LIBS gw_sim)
add_test(NAME sim_cli COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/sim_cli_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(sim_cli PROPERTIES TIMEOUT 900)
add_test(NAME sim_mem_cli COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/sim_mem_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(sim_mem_cli PROPERTIES TIMEOUT 120)
