find_package(Boost 1.74 REQUIRED)  # header-only Boost.Random (ziggurat normal)
file(GLOB UWB_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME sim SOURCES ${UWB_SIM_SOURCES} DEPS uwb::model uwb::follow uwb::relative uwb::sync Boost::headers)
# UWB_UNITY_LIBS: these share file-local names with a neighbour and compile alone. Five define
# their own `require` with different parameter types: in one source, overload resolution
# would pick a neighbour's (a build error only when that leaves one unused).
set_source_files_properties(airtime.cpp channel.cpp cir.cpp clock.cpp trajectory.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
