find_package(Boost 1.74 REQUIRED)  # header-only Boost.Random (ziggurat normal)
file(GLOB UWB_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME sim SOURCES ${UWB_SIM_SOURCES} DEPS uwb::model uwb::follow Boost::headers)
# UWB_UNITY_LIBS: cir.cpp and clock.cpp share a file-local name with a neighbour and compile alone.
set_source_files_properties(cir.cpp clock.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
