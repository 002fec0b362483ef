# Analysis I tests, included from tests/CMakeLists.txt (gw_add_test builds tests/<name>.c).
gw_add_test(test_profile LIBS gw_analyze)
gw_add_test(test_front LIBS gw_analyze)
gw_add_test(test_fit LIBS gw_analyze)
gw_add_test(test_model LIBS gw_analyze)
gw_add_test(test_table LIBS gw_analyze)

# granwave analyze / plot end to end, on synthetic trajectories made by a Python script
find_program(GW_ANALYZE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME cli_analyze
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/analyze/cli_analyze_test.sh $<TARGET_FILE:granwave>
                 ${GW_ANALYZE_PYTHON} ${CMAKE_SOURCE_DIR}/tests/analyze)
set_tests_properties(cli_analyze PROPERTIES TIMEOUT 300)

# the font stack under the plots keeps caches for the life of the process
foreach(t test_table cli_analyze)
  set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
               "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/analyze/lsan.supp")
endforeach()
include(${CMAKE_SOURCE_DIR}/analyze/order_tests.cmake)
