# sim tests, included by tests/CMakeLists.txt when gw_sim is part of the build.
gw_add_test(test_sim_geometry LIBS gw_sim)
gw_add_test(test_sim LIBS gw_sim)
gw_add_test(test_sim_mc LIBS gw_sim)
add_test(NAME sim_cli COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/sim_cli_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(sim_cli PROPERTIES TIMEOUT 900)
gw_add_test(test_checkpoint LIBS gw_sim)
