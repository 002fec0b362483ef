# The Python module `granwave` (python/granwave): cffi's API mode over the same static
# libraries as the program.  build_ffi.py emits the extension's C source; CMake compiles it
# as granwave/_gw*.so into <build>/python, beside a copy of the pure-Python part, so
# `PYTHONPATH=<build>/python python3 -c 'import granwave'` works from the build tree.
# Debian: python3-dev python3-cffi python3-numpy (python3-pytest for the tests).
set(Python3_EXECUTABLE ${GW_SYSTEM_PYTHON})
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)

set(gw_py_out ${CMAKE_BINARY_DIR}/python/granwave)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/_gw.c
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/build_ffi.py
          ${CMAKE_CURRENT_BINARY_DIR}/_gw.c
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/build_ffi.py
  COMMENT "cffi: the C source of granwave._gw")
Python3_add_library(gw_python MODULE WITH_SOABI ${CMAKE_CURRENT_BINARY_DIR}/_gw.c)
set_target_properties(gw_python PROPERTIES OUTPUT_NAME _gw LIBRARY_OUTPUT_DIRECTORY ${gw_py_out})
# cffi's generated code is not ours to keep warning-free
target_compile_options(gw_python PRIVATE -w)
target_link_libraries(gw_python PRIVATE gw_sim gw_render gw_order gw_analyze gw_core)

# the pure-Python part, copied at build time so edits show without reconfiguring
add_custom_target(gw_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/granwave/__init__.py
          ${gw_py_out}/__init__.py)
add_dependencies(gw_python gw_python_files)
