# laprob_iiwa_sim: the robot side of FRI 1.x for an LBR iiwa 7 R800 (session state machine,
# connection quality, servo dynamics, gravity torques, safety stop, seeded loss / delay /
# reordering), as a library for lockstep tests and as the real-time executable laprob_iiwa_sim.
# laprob_fri_bench measures the client's cycle cost and a loopback round trip against it.
add_library(laprob_iiwa_sim
  src/gravity.cpp
  src/servo.cpp
  src/impairment.cpp
  src/quality_meter.cpp
  src/simulator.cpp
)
add_library(laprob::iiwa_sim ALIAS laprob_iiwa_sim)
target_include_directories(laprob_iiwa_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_iiwa_sim PUBLIC laprob_fri laprob_common)
target_compile_features(laprob_iiwa_sim PUBLIC cxx_std_17)
laprob_warnings(laprob_iiwa_sim)

# The executable carries the library's name; its target name differs (targets are unique).
add_executable(laprob_iiwa_sim_exe tools/iiwa_sim_main.cpp)
set_target_properties(laprob_iiwa_sim_exe PROPERTIES OUTPUT_NAME laprob_iiwa_sim)
# laprob_daemon: the arm description reader (--arm, --daemon-config; issue 9).
target_link_libraries(laprob_iiwa_sim_exe PRIVATE laprob_iiwa_sim laprob_daemon fmt::fmt)
laprob_warnings(laprob_iiwa_sim_exe)

find_package(Threads REQUIRED)
add_executable(laprob_fri_bench tools/fri_bench.cpp)
target_link_libraries(laprob_fri_bench PRIVATE laprob_iiwa_sim laprob_fri fmt::fmt Threads::Threads)
laprob_warnings(laprob_fri_bench)
