# Benchmarks (not tests): Google Benchmark kernels and a batch solver for side-by-side runs.
find_package(benchmark REQUIRED)
add_executable(uwb_bench solve_bench.cpp)
target_link_libraries(uwb_bench PRIVATE uwb::solve benchmark::benchmark benchmark::benchmark_main)
uwb_target_defaults(uwb_bench)

add_executable(uwb_batch_solve batch_solve.cpp)
target_link_libraries(uwb_batch_solve PRIVATE uwb::solve)
uwb_target_defaults(uwb_batch_solve)

# Simulator speed into memory, JSONL and CSV (bench/compare_simpy.py runs it beside SimPy).
add_executable(uwb_sim_rate sim_rate.cpp)
target_link_libraries(uwb_sim_rate PRIVATE uwb::sim uwb::io)
uwb_target_defaults(uwb_sim_rate)

# TDoA fixes per second: the fixed-size FixedTdoa path against the general solve_tdoa (ratio).
# The allocation counter both rate benchmarks report with (malloc_count.hpp).
add_library(uwb_bench_malloc_count STATIC malloc_count.cpp)
uwb_target_defaults(uwb_bench_malloc_count)

add_executable(uwb_tdoa_rate tdoa_rate.cpp)
target_link_libraries(uwb_tdoa_rate PRIVATE uwb::solve uwb_bench_malloc_count)
uwb_target_defaults(uwb_tdoa_rate)

# The DTDoA tag pipeline: rx records in, fixes out, on the fixed and the general TDoA solver.
add_executable(uwb_dtdoa_rate dtdoa_rate.cpp)
find_package(Threads REQUIRED)
target_link_libraries(uwb_dtdoa_rate PRIVATE uwb::sync uwb::sim Threads::Threads)
uwb_target_defaults(uwb_dtdoa_rate)

# EKF scalar range updates: uwb::filter against a C-style re-implementation of the Crazyflie
# firmware's kalmanCoreScalarUpdate in the same run (bench/compare_numpy_ekf.py adds numpy).
add_executable(uwb_ekf_range_rate ekf_range_rate.cpp)
target_link_libraries(uwb_ekf_range_rate PRIVATE uwb::filter uwb_bench_malloc_count)
uwb_target_defaults(uwb_ekf_range_rate)

# Classical MDS and SMACOF rates (bench/compare_sklearn_mds.py runs them beside sklearn).
add_executable(uwb_mds_rate mds_rate.cpp)
target_link_libraries(uwb_mds_rate PRIVATE uwb::relative)
uwb_target_defaults(uwb_mds_rate)

# The robust solvers over random layouts with one or two outliers (tests/solve/robust_test.cpp
# runs 40 trials per case; this runs thousands, and the minimal-redundancy case).
add_executable(uwb_robust_mc robust_mc.cpp)
target_link_libraries(uwb_robust_mc PRIVATE uwb::solve)
uwb_target_defaults(uwb_robust_mc)
