# Every test of the project is registered here: one cmocka program per module, the CLI
# tests, the ASE cross-check and the figures end to end (the fuzz replays: tests/fuzz/).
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

# core
gw_add_test(test_errors)
gw_add_test(test_numbers)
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
# sweeps on one process: beds deposited from --n and --box lists, analyze bulk|front --sweep
add_test(NAME sim_sweep COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/sweep_test.sh $<TARGET_FILE:granwave>)
set_tests_properties(sim_sweep PROPERTIES TIMEOUT 300)
# ensembles across MPI ranks, byte-identical to one process (mpirun --oversubscribe)
add_test(NAME sim_mpi COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/mpi_test.sh $<TARGET_FILE:granwave>
                              ${MPIEXEC_EXECUTABLE})
set_tests_properties(sim_mpi PROPERTIES TIMEOUT 600)
if(GW_SANITIZE) # Open MPI does not free what MPI_Init allocates; the one-process tests check ours
  set_tests_properties(sim_mpi PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0" TIMEOUT 1200)
endif()
# analysis across frames: profile, bulk, voronoi and order over threads and ranks, the same bytes
add_test(NAME analyze_mpi COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/frames_mpi_test.sh
                                  $<TARGET_FILE:granwave> ${MPIEXEC_EXECUTABLE})
set_tests_properties(analyze_mpi PROPERTIES TIMEOUT 600)
if(GW_SANITIZE)
  set_tests_properties(analyze_mpi PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0" TIMEOUT 1200)
endif()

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
gw_add_test(test_render LIBS gw_scene gw_render)
gw_add_test(test_render_io LIBS gw_scene gw_render)
gw_add_test(test_dynload LIBS gw_render)
target_include_directories(test_dynload PRIVATE ${CMAKE_SOURCE_DIR}/render)

# the CLI end to end
add_test(NAME render_cli
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/render_test.sh $<TARGET_FILE:granwave>
                 ${GW_TEST_DATA} ${CMAKE_SOURCE_DIR})
set_tests_properties(render_cli PROPERTIES TIMEOUT 300)

# movies decoded back by Debian's ffmpeg and ffprobe
add_test(NAME movie_cli
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/movie_test.sh $<TARGET_FILE:granwave> ${GW_TEST_DATA})
set_tests_properties(movie_cli PROPERTIES TIMEOUT 300)
# GL back ends, FFmpeg and MPI loaded on first use only (the dynamic loader's log)
add_test(NAME lazy_libs
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/lazy_libs_test.sh $<TARGET_FILE:granwave> ${GW_TEST_DATA})
set_tests_properties(lazy_libs PROPERTIES TIMEOUT 120)

# Mesa keeps some driver state for the life of the process
foreach(t test_render test_render_io render_cli movie_cli lazy_libs)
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
# the stages.ini format: malformed files, a synthetic sample end to end with its stamps
add_test(NAME figure_stages
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/figure/stages_test.sh $<TARGET_FILE:granwave>
                 ${CMAKE_SOURCE_DIR})
# every sample end to end at the CI size (granwave figure all --small)
add_test(NAME figure_e2e
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/figure/figure_test.sh $<TARGET_FILE:granwave>
                 ${CMAKE_SOURCE_DIR} ${GW_SYSTEM_PYTHON})
set_tests_properties(figure_e2e PROPERTIES TIMEOUT 2400 PROCESSORS 2)
# a process may plot (fontconfig caches) and render (Mesa state): LeakSanitizer
# takes one suppressions file, so join the stages' files
set(gw_figure_supp ${CMAKE_CURRENT_BINARY_DIR}/figure_lsan.supp)
file(WRITE ${gw_figure_supp} "")
foreach(stage analyze render)
  file(READ ${CMAKE_SOURCE_DIR}/${stage}/lsan.supp gw_supp_text)
  file(APPEND ${gw_figure_supp} "${gw_supp_text}")
endforeach()
# the cli test's commands plot and render too
foreach(t figure_e2e cli)
  set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
               "LSAN_OPTIONS=suppressions=${gw_figure_supp}:print_suppressions=0")
endforeach()

# every one-line mutation of `make mutate` still applies to the code as it is now
add_test(NAME mutations_apply
         COMMAND ${GW_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/mutate/check.py ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/mutate/mutations.txt)

# the Python module (python/) against the command line, with Debian's pytest
add_test(NAME python_module
         COMMAND ${GW_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
set(gw_py_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "GRANWAVE=$<TARGET_FILE:granwave>")
if(GW_SANITIZE)
  # the interpreter is not built with the sanitizers: their runtime must be loaded first
  # (with libstdc++, or ASan cannot intercept the exceptions CGAL's filters throw), and the
  # interpreter's own allocations are not ours to report as leaks
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE gw_asan_rt OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE gw_cxx_rt OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND gw_py_env "LD_PRELOAD=${gw_asan_rt}:${gw_cxx_rt}" "ASAN_OPTIONS=detect_leaks=0")
endif()
set_tests_properties(python_module PROPERTIES TIMEOUT 300 ENVIRONMENT "${gw_py_env}")
