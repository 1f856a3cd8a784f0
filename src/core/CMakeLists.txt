uwb_module(NAME core SOURCES check.cpp chi_square.cpp records.cpp stats.cpp DEPS Eigen3::Eigen)
