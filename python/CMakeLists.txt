# The Python module `uwbkit` (pybind11 from Debian's python3-pybind11): a package directory
# uwbkit/ in the build tree (__init__.py, the _uwbkit extension, the .pyi stub), installed into
# the interpreter's site-packages under the prefix. The top-level CMakeLists.txt found
# Python3 (UWB_PYTHON_EXECUTABLE) and pybind11 before adding this directory.
set(UWB_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/uwbkit)

# The stub's docstrings become the extension's (stub_docs.py): one source for both.
set(UWB_PYTHON_DOCS ${CMAKE_CURRENT_BINARY_DIR}/gen/docstrings.hpp)
add_custom_command(OUTPUT ${UWB_PYTHON_DOCS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/gen
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stub_docs.py ${CMAKE_CURRENT_SOURCE_DIR}/uwbkit/_uwbkit.pyi ${UWB_PYTHON_DOCS}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stub_docs.py ${CMAKE_CURRENT_SOURCE_DIR}/uwbkit/_uwbkit.pyi
  COMMENT "uwbkit: docstrings from _uwbkit.pyi")

# No link-time optimisation (pybind11's default in Release): the uwb libraries it links are not
# LTO objects, the hot loops are compiled in the binding's own sources, and the serial LTRANS
# step took five minutes of `make build` on two cores for no measured speed.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(_uwbkit ${UWB_PYTHON_DOCS}
  src/module.cpp src/bind_io.cpp src/bind_solve.cpp src/bind_relative.cpp src/bind_filter.cpp
  src/bind_sync.cpp src/bind_sim.cpp src/bind_studies.cpp)
target_link_libraries(_uwbkit PRIVATE uwb::solve uwb::relative uwb::filter uwb::sync uwb::sim uwb::swarm uwb::io)
target_include_directories(_uwbkit PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/gen)
uwb_target_defaults(_uwbkit)
set_target_properties(_uwbkit PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${UWB_PYTHON_PACKAGE_DIR})

# The pure-Python part of the package beside the extension (copied when it changes).
set(UWB_PYTHON_FILES __init__.py _uwbkit.pyi py.typed)
foreach(f IN LISTS UWB_PYTHON_FILES)
  configure_file(uwbkit/${f} ${UWB_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

# Install: the interpreter's site-packages under the prefix. Debian's python3 searches
# PREFIX/lib/python3/dist-packages (for PREFIX /usr, /usr/local); other interpreters
# PREFIX/lib/pythonX.Y/site-packages.
if(Python3_SITEARCH MATCHES "dist-packages")
  set(_uwb_py_default lib/python3/dist-packages)
else()
  set(_uwb_py_default lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(UWB_PYTHON_INSTALL_DIR ${_uwb_py_default} CACHE STRING "Where `uwbkit` is installed, relative to the prefix")
install(TARGETS _uwbkit LIBRARY DESTINATION ${UWB_PYTHON_INSTALL_DIR}/uwbkit)
foreach(f IN LISTS UWB_PYTHON_FILES)
  install(FILES uwbkit/${f} DESTINATION ${UWB_PYTHON_INSTALL_DIR}/uwbkit)
endforeach()

# Tests: pytest on the build tree's package (python/tests; fast, no data needed).
if(UWB_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE _uwb_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_uwb_pytest EQUAL 0)
    add_test(NAME python.uwbkit
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python.uwbkit PROPERTIES LABELS python
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};UWB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    add_test(NAME python.install
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_test.sh ${PROJECT_BINARY_DIR}
                     ${PROJECT_BINARY_DIR}/install-python-test ${Python3_EXECUTABLE} ${UWB_PYTHON_INSTALL_DIR})
    set_tests_properties(python.install PROPERTIES LABELS "python;install" RUN_SERIAL TRUE)
  else()
    message(WARNING "python/: ${Python3_EXECUTABLE} has no pytest or numpy (Debian: python3-pytest python3-numpy); "
                    "the Python tests are not registered")
  endif()
endif()
