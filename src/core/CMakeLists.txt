uwb_module(NAME core SOURCES check.cpp records.cpp DEPS Eigen3::Eigen)
