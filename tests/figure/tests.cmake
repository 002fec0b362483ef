# The end-to-end test of every sample at the CI size (granwave figure all --small).
# Included by tests/CMakeLists.txt; granwave without the figure command is a configure error.
get_target_property(gw_figure_sources granwave SOURCES)
list(FILTER gw_figure_sources INCLUDE REGEX "cmd_figure\\.c$")
if(NOT gw_figure_sources)
  message(FATAL_ERROR "tests: granwave has no figure command (cli/cmd_figure.c)")
endif()
find_program(GW_FIGURE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME figure_e2e
         COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/figure_test.sh $<TARGET_FILE:granwave>
                 ${CMAKE_SOURCE_DIR} ${GW_FIGURE_PYTHON})
set_tests_properties(figure_e2e PROPERTIES TIMEOUT 2400 PROCESSORS 2)
# one process plots (fontconfig caches) and may render (Mesa state): LeakSanitizer
# takes one suppressions file, so join the stages' files
set(gw_figure_supp ${CMAKE_CURRENT_BINARY_DIR}/figure_lsan.supp)
file(WRITE ${gw_figure_supp} "")
foreach(stage analyze render)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${stage}/lsan.supp)
    file(READ ${CMAKE_SOURCE_DIR}/${stage}/lsan.supp gw_supp_text)
    file(APPEND ${gw_figure_supp} "${gw_supp_text}")
  endif()
endforeach()
set_property(TEST figure_e2e APPEND PROPERTY ENVIRONMENT "LSAN_OPTIONS=suppressions=${gw_figure_supp}")
