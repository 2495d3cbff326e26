find_package(benchmark REQUIRED)
find_package(orocos_kdl REQUIRED)

# laprob_bench_kinematics: the kinematics core against Orocos KDL (a peer, benchmark only).
add_executable(laprob_bench_kinematics bench_kinematics.cpp)
target_link_libraries(laprob_bench_kinematics PRIVATE laprob_common benchmark::benchmark ${orocos_kdl_LIBRARIES})
target_include_directories(laprob_bench_kinematics SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
laprob_warnings(laprob_bench_kinematics)

# A short smoke run in the test suite: every benchmark runs, and the chain solves every reachable
# target (the benchmark reports an error otherwise). Speed figures come from scripts/bench-kinematics.
add_test(NAME bench_kinematics_smoke
         COMMAND laprob_bench_kinematics --benchmark_min_time=0.01)
set_tests_properties(bench_kinematics_smoke PROPERTIES LABELS "kinematics;bench"
                     FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
