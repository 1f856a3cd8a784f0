find_package(Boost 1.74 REQUIRED)  # header-only Boost.Random (ziggurat normal)
file(GLOB UWB_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME sim SOURCES ${UWB_SIM_SOURCES} DEPS uwb::model uwb::follow Boost::headers)
