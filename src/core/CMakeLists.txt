uwb_module(NAME core SOURCES check.cpp chi_square.cpp records.cpp DEPS Eigen3::Eigen)
