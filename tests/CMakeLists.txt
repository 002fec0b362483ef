# Every test of the project is registered here: one cmocka program per module, the CLI
# tests, the ASE cross-check and the figures end to end (the fuzz replays: tests/fuzz/).
find_package(Threads REQUIRED)
set(GW_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
# the scripted tests use the system interpreter: Debian's python3 with numpy and ASE
find_program(GW_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)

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

# core
gw_add_test(test_errors)
gw_add_test(test_frame)
gw_add_test(test_xyz)
gw_add_test(test_afile)
gw_add_test(test_lammps)
gw_add_test(test_cells)
gw_add_test(test_grid)
gw_add_test(test_rng)
gw_add_test(test_select)

# sim
gw_add_test(test_sim_geometry LIBS gw_sim)
gw_add_test(test_sim LIBS gw_sim)
gw_add_test(test_sim_mc LIBS gw_sim)
gw_add_test(test_sim_mem LIBS gw_sim)
add_test(NAME sim_cli COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/sim_cli_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(sim_cli PROPERTIES TIMEOUT 900)
add_test(NAME sim_mem_cli COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/sim_mem_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(sim_mem_cli PROPERTIES TIMEOUT 120)
gw_add_test(test_checkpoint LIBS gw_sim)

# analyze
gw_add_test(test_profile LIBS gw_analyze)
gw_add_test(test_front LIBS gw_analyze)
gw_add_test(test_fit LIBS gw_analyze)
gw_add_test(test_model LIBS gw_analyze)
gw_add_test(test_table LIBS gw_analyze)

# granwave analyze / plot end to end, on synthetic trajectories made by a Python script
add_test(NAME cli_analyze
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/analyze/cli_analyze_test.sh $<TARGET_FILE:granwave>
                 ${GW_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/tests/analyze)
set_tests_properties(cli_analyze PROPERTIES TIMEOUT 300)

# the font stack under the plots keeps caches for the life of the process
foreach(t test_table cli_analyze)
  set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
               "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/analyze/lsan.supp")
endforeach()

# order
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
  target_sources(test_voronoi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/voro_ref.cpp)
  target_include_directories(test_voronoi SYSTEM PRIVATE ${GW_VORO_INCLUDE}/voro++)
  target_link_libraries(test_voronoi PRIVATE ${GW_VORO_LIB})
  target_compile_definitions(test_voronoi PRIVATE GW_HAVE_VORO)
endif()

# granwave analyze voronoi / order / layers end to end
add_test(NAME cli_order
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/order/cli_order_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(cli_order PROPERTIES TIMEOUT 300)
add_test(NAME cli_layers
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/order/cli_layers_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(cli_layers PROPERTIES TIMEOUT 300)

# render
gw_add_test(test_render LIBS gw_render)
gw_add_test(test_render_io LIBS gw_render)

# the CLI end to end
add_test(NAME render_cli
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/render_test.sh $<TARGET_FILE:granwave>
                 ${GW_TEST_DATA} ${CMAKE_SOURCE_DIR})
set_tests_properties(render_cli PROPERTIES TIMEOUT 300)

# Mesa keeps some driver state for the life of the process
foreach(t test_render test_render_io render_cli)
  set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
               "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/render/lsan.supp")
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

# a real client reads what we write: Debian's python3-ase
add_test(NAME ase_reads_our_xyz
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ase/ase_test.sh $<TARGET_FILE:granwave>
         ${GW_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/ase/ase_check.py ${GW_TEST_DATA})
# every sample end to end at the CI size (granwave figure all --small)
add_test(NAME figure_e2e
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/figure/figure_test.sh $<TARGET_FILE:granwave>
                 ${CMAKE_SOURCE_DIR} ${GW_SYSTEM_PYTHON})
set_tests_properties(figure_e2e PROPERTIES TIMEOUT 2400 PROCESSORS 2)
# one process plots (fontconfig caches) and may render (Mesa state): LeakSanitizer
# takes one suppressions file, so join the stages' files
set(gw_figure_supp ${CMAKE_CURRENT_BINARY_DIR}/figure_lsan.supp)
file(WRITE ${gw_figure_supp} "")
foreach(stage analyze render)
  file(READ ${CMAKE_SOURCE_DIR}/${stage}/lsan.supp gw_supp_text)
  file(APPEND ${gw_figure_supp} "${gw_supp_text}")
endforeach()
set_property(TEST figure_e2e APPEND PROPERTY ENVIRONMENT "LSAN_OPTIONS=suppressions=${gw_figure_supp}")
