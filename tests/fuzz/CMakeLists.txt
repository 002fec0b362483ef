# tests/fuzz -- libFuzzer targets, one per parser.  Every build makes replay_<t> (the target
# with a plain main()) and ctest replays the seed corpus corpus/<t>/ and every past crash
# crashes/<t>/ through it, so `make test` catches a regression without clang.  With
# -DGW_FUZZ=ON (clang; `make fuzz` sets it up in build-fuzz) it also makes fuzz_<t>, the
# libFuzzer program that run.sh runs.
option(GW_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(here ${CMAKE_CURRENT_SOURCE_DIR})
set(GW_FUZZ_TARGETS xyz lammps select numbers checkpoint scene)

function(gw_fuzz_libs exe t)
  target_include_directories(${exe} PRIVATE ${here})
  target_link_libraries(${exe} PRIVATE gw_core m)
  if(t STREQUAL "checkpoint")
    target_link_libraries(${exe} PRIVATE gw_sim)
  elseif(t STREQUAL "scene")
    target_link_libraries(${exe} PRIVATE gw_scene)
  elseif(t STREQUAL "numbers")
    target_sources(${exe} PRIVATE ${CMAKE_SOURCE_DIR}/cli/opts.c)
    target_include_directories(${exe} PRIVATE ${CMAKE_SOURCE_DIR}/cli)
  endif()
endfunction()

add_custom_target(gw_fuzz)
foreach(t ${GW_FUZZ_TARGETS})
  add_executable(replay_${t} ${here}/fuzz_${t}.c ${here}/replay.c)
  gw_fuzz_libs(replay_${t} ${t})
  add_test(NAME fuzz_replay_${t} COMMAND replay_${t} ${here}/corpus/${t} ${here}/crashes/${t})
  set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 300)
  if(GW_FUZZ)
    add_executable(fuzz_${t} ${here}/fuzz_${t}.c)
    gw_fuzz_libs(fuzz_${t} ${t})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    add_dependencies(gw_fuzz fuzz_${t} replay_${t})
  endif()
endforeach()
