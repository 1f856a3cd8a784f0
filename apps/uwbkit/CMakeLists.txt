find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
file(GLOB UWBKIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(uwbkit ${UWBKIT_SOURCES})
target_link_libraries(uwbkit PRIVATE uwb::solve uwb::relative uwb::sync uwb::swarm uwb::sim uwb::io CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(uwbkit PRIVATE UWBKIT_VERSION="${PROJECT_VERSION}")
uwb_target_defaults(uwbkit)
# UWB_UNITY_APP: the commands compile in batches of eight. CLI11 2.1 is header-only, and every
# source that includes it compiles its virtual functions and validator objects again (about
# 8 s of a source's 18 s at -O3); a batch pays that once. These studies keep file-local
# helpers of the same names as their neighbours' (quantile, g17, Stats, ...) and compile alone.
if(UWB_UNITY_APP)
  set_target_properties(uwbkit PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  set_source_files_properties(
    study_dtdoa.cpp study_follow.cpp study_follow_tracking.cpp study_swarm.cpp study_way.cpp
    PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
install(TARGETS uwbkit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The files uwbkit ships (scenarios, example records), found at run time beside the binary
# (share.hpp): installed to <prefix>/share/uwbkit and staged in <build>/share/uwbkit, so the
# build tree's uwbkit finds them the same way an installed one does.
file(GLOB _uwbkit_scenarios CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
file(GLOB _uwbkit_examples CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/examples/*)
foreach(f ${_uwbkit_scenarios})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${CMAKE_BINARY_DIR}/share/uwbkit/scenarios/${n} COPYONLY)
endforeach()
foreach(f ${_uwbkit_examples})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${CMAKE_BINARY_DIR}/share/uwbkit/examples/${n} COPYONLY)
endforeach()
install(FILES ${_uwbkit_scenarios} DESTINATION ${CMAKE_INSTALL_DATADIR}/uwbkit/scenarios)
install(FILES ${_uwbkit_examples} DESTINATION ${CMAKE_INSTALL_DATADIR}/uwbkit/examples)
