# Helpers shared by every uwbkit target: warnings, sanitizers, one library per module.

function(uwb_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    -Wno-missing-field-initializers)  # designated initializers leave the rest defaulted on purpose
  if(UWB_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(UWB_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# uwb_module(NAME <name> SOURCES ... DEPS ...): library uwb_<name>, alias uwb::<name>,
# exported as uwb::<name> from an install.
function(uwb_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(uwb_${M_NAME} ${M_SOURCES})
  add_library(uwb::${M_NAME} ALIAS uwb_${M_NAME})
  set_target_properties(uwb_${M_NAME} PROPERTIES EXPORT_NAME ${M_NAME} OUTPUT_NAME uwb_${M_NAME}
                                                 POSITION_INDEPENDENT_CODE ON)
  target_include_directories(uwb_${M_NAME} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(uwb_${M_NAME} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  target_compile_features(uwb_${M_NAME} PUBLIC cxx_std_20)
  uwb_target_defaults(uwb_${M_NAME})
  # UWB_UNITY_LIBS: the module's sources as one unity source. In make test's sanitizer build
  # (-O0) parsing the shared headers dominates: src/io's twelve sources took 75.6 s of CPU one
  # by one and 40.5 s together. At -O3 the optimiser dominates and it measured no faster, so
  # the Release libraries stay the objects a plain build ships. A source that shares a
  # file-local name with a neighbour compiles alone (SKIP_UNITY_BUILD_INCLUSION in its
  # module's CMakeLists.txt).
  if(UWB_UNITY_LIBS)
    set_target_properties(uwb_${M_NAME} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  install(TARGETS uwb_${M_NAME} EXPORT uwbkitTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

# uwb_test(NAME <name> SOURCES ... DEPS ... [LABELS ...]): one GoogleTest executable per module.
function(uwb_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  # tests/common: helpers every suite may use (seed.hpp: printed seeds, the library's generator).
  target_include_directories(${T_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  target_compile_definitions(${T_NAME} PRIVATE
    UWB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    UWB_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  uwb_target_defaults(${T_NAME})
  # UWB_UNITY_TESTS: a test binary's suites share unity sources, so gtest's and Eigen's headers
  # and templates are compiled once per batch instead of once per suite (about a third less
  # compile time). The libraries have their own option, UWB_UNITY_LIBS (uwb_module above).
  if(UWB_UNITY_TESTS)
    set_target_properties(${T_NAME} PROPERTIES UNITY_BUILD ON)
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()
