# uwb::swarm: the cooperative UAV swarm of thesis 3.3 (docs/swarm.md): hover/move roles, the
# infrastructure estimate (MDS at start, distributed majorization after), the ground entity's
# DTDoA fix from the UAVs' broadcast estimates, and the seeded measurement-model missions and
# Monte Carlo of Table 3.5 and Figs 3.23-3.24. Floors: after sync (DESIGN.md).
file(GLOB UWB_SWARM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME swarm SOURCES ${UWB_SWARM_SOURCES} DEPS uwb::relative uwb::sync uwb::solve)
