cmake_minimum_required(VERSION 3.25)
project(uwbkit VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Ultra-wideband positioning toolkit and engine")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(UWB_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(UWB_TOP_LEVEL ON)
endif()

option(UWB_WERROR "Treat warnings as errors" OFF)
option(UWB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(UWB_BUILD_TESTS "Build the unit tests" ${UWB_TOP_LEVEL})
option(UWB_BUILD_APPS "Build the uwbkit command line" ON)
option(UWB_BUILD_BENCH "Build the Google Benchmark targets" ${UWB_TOP_LEVEL})
option(UWB_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(UWB_BUILD_EXAMPLES "Build the examples (examples/)" ${UWB_TOP_LEVEL})
option(UWB_UNITY_TESTS "Compile each test binary as a unity build (make test; cmake/UwbTargets.cmake)" OFF)
option(UWB_UNITY_APP "Compile the uwbkit command line as a unity build (make build; apps/uwbkit)" OFF)
option(UWB_UNITY_LIBS "Compile each library as one unity source (make test's sanitizer build; cmake/UwbTargets.cmake)" OFF)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(UwbTargets)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(src)
if(UWB_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(UWB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UWB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(UWB_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(UWB_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# ---- the Python module (python/): pybind11 from Debian, for UWB_PYTHON_EXECUTABLE ----
# Debian's interpreter by default (it has python3-numpy and python3-scipy), never whatever
# `python3` is first on PATH. UWB_BUILD_PYTHON is ON by default when pybind11 and the
# interpreter's headers are found; ON without them is an error.
set(UWB_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the Python module is built for")
if(NOT DEFINED UWB_BUILD_PYTHON OR UWB_BUILD_PYTHON)
  set(Python3_EXECUTABLE ${UWB_PYTHON_EXECUTABLE})
  find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)  # with Python3 found: pybind11's FindPython mode
  endif()
endif()
set(_uwb_python_found OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(_uwb_python_found ON)
endif()
option(UWB_BUILD_PYTHON "Build the Python module uwbkit (python/; needs python3-pybind11, python3-dev)" ${_uwb_python_found})
if(UWB_BUILD_PYTHON)
  if(NOT _uwb_python_found)
    message(FATAL_ERROR "UWB_BUILD_PYTHON=ON but pybind11 or the headers of ${UWB_PYTHON_EXECUTABLE} were not found "
                        "(Debian: apt-get install python3-pybind11 python3-dev; or -DUWB_BUILD_PYTHON=OFF)")
  endif()
  message(STATUS "uwbkit: Python module for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")
  add_subdirectory(python)
else()
  message(STATUS "uwbkit: no Python module (UWB_BUILD_PYTHON=OFF; needs python3-pybind11 and python3-dev)")
endif()

# ---- install and package config: find_package(uwbkit) from an install tree ----
include(CMakePackageConfigHelpers)
install(DIRECTORY include/uwb DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT uwbkitTargets NAMESPACE uwb:: FILE uwbkitTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uwbkit)
configure_package_config_file(cmake/uwbkitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/uwbkitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uwbkit)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/uwbkitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/uwbkitConfig.cmake ${PROJECT_BINARY_DIR}/uwbkitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uwbkit)
