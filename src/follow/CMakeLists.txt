# uwb::follow: the on-board part of the UAV leader-follower of thesis 3.1 (docs/follow.md).
# Floors: core, model, solve, filter (DESIGN.md).
file(GLOB UWB_FOLLOW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME follow SOURCES ${UWB_FOLLOW_SOURCES} DEPS uwb::model uwb::solve uwb::filter)
