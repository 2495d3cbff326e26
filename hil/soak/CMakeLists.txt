# The soak run (README.md here): the whole simulated robot in real time for a configurable time,
# the operator repeating its script, with faults sprinkled in on a seeded schedule (CAN frame
# bursts, forged and replayed master datagrams, master-link dropouts), every reaction checked from
# the telemetry, and the resident size of the robot's processes at start and end.
# scripts/soak drives it; laprob_soak_operator takes the scripted operator's place in scripts/run-sim.

add_executable(laprob_soak_operator soak_operator_main.cpp)
target_link_libraries(laprob_soak_operator PRIVATE laprob_teleop fmt::fmt)
laprob_warnings(laprob_soak_operator)

if(NOT LAPROB_BUILD_TESTS)
  return()
endif()

# A short soak (60 s of robot time, ~8 faults; LAPROB_SOAK_SHORT_S: the sanitizer preset ci-asan
# runs 42 s, about the shortest with every fault kind of the seed-1 schedule carried out: can,
# forge, replay, and the dropout due at 19.8 s, which waits for the script's next calm segment, the
# second pass's "steady" at 36.6 s). Five real-time processes: one at a time
# with the other real-time scenarios (RESOURCE_LOCK wrist_realtime). Every program it runs is built
# in this tree before ctest runs (--no-build).
# A run that a stall of the shared machine spoiled (exit 4: a link-timeout fault it explains) is
# repeated, three runs at most (soak_test.sh), as the daemon scenarios do.
set(LAPROB_SOAK_SHORT_S 60 CACHE STRING "soak_short: seconds of robot time (scripts/soak --duration-s, at least 30)")
laprob_add_hil_host_test(soak_short
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/soak_test.sh ${PROJECT_SOURCE_DIR}/scripts/soak ${LAPROB_HIL_RESULTS_DIR}/soak_short
          --duration-s ${LAPROB_SOAK_SHORT_S} --seed 1 --build-dir ${CMAKE_BINARY_DIR} --no-build
  TIMEOUT 600
  LABELS faults)
set_tests_properties(soak_short PROPERTIES RESOURCE_LOCK wrist_realtime)
