# One test program per module (cmocka), the CLI tests, and the ASE cross-check.
find_package(Threads REQUIRED)
set(GW_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

# gw_add_test(name [LIBS lib...]): build tests/<name>.c and register it with ctest.
function(gw_add_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.c)
  target_link_libraries(${name} PRIVATE ${T_LIBS} gw_core PkgConfig::CMOCKA Threads::Threads m)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # the sanitizers run the heavier tests (Voronoi, order) 5-10x slower, more on a busy machine
  if(GW_SANITIZE)
    set(timeout 1200)
  else()
    set(timeout 300)
  endif()
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "GW_TEST_DATA=${GW_TEST_DATA}" TIMEOUT ${timeout})
endfunction()

gw_add_test(test_errors)
gw_add_test(test_frame)
gw_add_test(test_xyz)
gw_add_test(test_afile)
# every stage's tests are required: a missing file or stage is a configure error, never a
# smaller suite that passes
include(${CMAKE_CURRENT_SOURCE_DIR}/core_tests.cmake)
foreach(stage sim analyze render)
  if(NOT TARGET gw_${stage})
    message(FATAL_ERROR "tests: the ${stage} stage (gw_${stage}) is not part of the build")
  endif()
  include(${CMAKE_SOURCE_DIR}/${stage}/tests.cmake)
endforeach()

# across stages: the simulator's measurements against analyze's
gw_add_test(test_sim_bulk LIBS gw_sim gw_analyze)

# command-line behaviour: exit codes, messages, nothing written on failure
add_test(NAME cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:granwave>
         ${GW_TEST_DATA})
set_tests_properties(cli PROPERTIES TIMEOUT 300)
add_test(NAME cli_hardening COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/hardening_test.sh
         $<TARGET_FILE:granwave> ${GW_TEST_DATA})
# it renders: Mesa keeps some driver state for the life of the process
set_tests_properties(cli_hardening PROPERTIES TIMEOUT 300
                     ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/render/lsan.supp:print_suppressions=0")

# a real client reads what we write: Debian's python3-ase (the system interpreter)
find_program(GW_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME ase_reads_our_xyz
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ase/ase_test.sh $<TARGET_FILE:granwave>
         ${GW_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/ase/ase_check.py ${GW_TEST_DATA})
include(${CMAKE_CURRENT_SOURCE_DIR}/figure/tests.cmake)
