# Renderer tests (included by tests/CMakeLists.txt when gw_render is built).
gw_add_test(test_render LIBS gw_render)
gw_add_test(test_render_io LIBS gw_render)

# the CLI end to end (granwave must have the render subcommand)
get_target_property(gw_cli_sources granwave SOURCES)
list(FILTER gw_cli_sources INCLUDE REGEX "cmd_render\\.c$")
if(NOT gw_cli_sources)
  message(FATAL_ERROR "tests: granwave has no render command (cli/cmd_render.c)")
endif()
add_test(NAME render_cli
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/cli/render_test.sh $<TARGET_FILE:granwave>
                 ${GW_TEST_DATA} ${CMAKE_SOURCE_DIR})
set_tests_properties(render_cli PROPERTIES TIMEOUT 300)

# Mesa keeps some driver state for the life of the process
foreach(t test_render test_render_io render_cli)
  if(TEST ${t})
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
                 "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/render/lsan.supp")
  endif()
endforeach()
