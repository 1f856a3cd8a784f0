# Golden outputs (tests/golden/golden.py): one ctest per pipeline case, each running the built
# uwbkit on a small seeded scenario and comparing its files with tests/golden/<case>/ within the
# tolerances stated in golden.py. Regenerate with scripts/regen-golden (make golden).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(_golden ${CMAKE_CURRENT_SOURCE_DIR}/golden.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_golden})
execute_process(COMMAND ${Python3_EXECUTABLE} ${_golden} --list OUTPUT_VARIABLE _golden_cases
                RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "tests/golden/golden.py --list failed")
endif()
foreach(c ${_golden_cases})
  add_test(NAME golden_${c}
           COMMAND ${Python3_EXECUTABLE} ${_golden} --uwbkit $<TARGET_FILE:uwbkit>
                   --src ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/work --case ${c})
  set_tests_properties(golden_${c} PROPERTIES LABELS golden)
endforeach()
add_test(NAME golden_selftest
         COMMAND ${Python3_EXECUTABLE} ${_golden} --self-test --work ${CMAKE_CURRENT_BINARY_DIR}/selftest)
set_tests_properties(golden_selftest PROPERTIES LABELS golden)
