# The daemon scenarios (README.md here): the whole simulated robot (scripts/run-sim: laprob_iiwa_sim,
# laprob_wrist_node, laprobd, laprob_scripted_operator) with one fault each, on the userspace bus
# (hil_local_daemon_*) and on vcan0 in the UML guest (hil_vcan_daemon_*); and the main job itself
# over real UDP loopback (daemon_main_job_udp). Added by hil/CMakeLists.txt when tests are on.

# The bus side of the checks (laprob_wrist_log_check does decode, loss and busoff).
add_executable(laprob_daemon_bus_check bus_check.cpp ${PROJECT_SOURCE_DIR}/hil/scenarios/wrist/can_log.cpp)
find_package(CLI11 REQUIRED)
target_link_libraries(laprob_daemon_bus_check PRIVATE laprob_wrist_link laprob_can laprob_protocol fmt::fmt CLI11::CLI11)
laprob_warnings(laprob_daemon_bus_check)

set(daemon_scenario ${CMAKE_CURRENT_SOURCE_DIR}/daemon_scenario.sh)
# Every program a scenario runs is built before the tests run (run-sim --no-build finds them in
# the build tree); the scenario takes the checkers' paths.
set(daemon_scenario_tools
  ${PROJECT_SOURCE_DIR}/scripts/run-sim ${CMAKE_BINARY_DIR}
  $<TARGET_FILE:laprob_wrist_log_check> $<TARGET_FILE:laprob_daemon_bus_check>
  $<TARGET_FILE:laprob_can_dump> $<TARGET_FILE:laprob_can_send> $<TARGET_FILE:laprob_log2csv>
  ${PROJECT_SOURCE_DIR}/protocol/laprob.dbc)

# The userspace bus, real time at the shipped config/sim.yaml: every scenario. They are real-time
# runs of five processes (SCHED_FIFO where permitted): one at a time, and not beside the wrist
# scenarios (RESOURCE_LOCK).
foreach(scenario normal command-loss inject bus-off restart)
  string(REPLACE "-" "_" name ${scenario})
  laprob_add_hil_host_test(hil_local_daemon_${name}
    COMMAND ${daemon_scenario} ${scenario} local:auto ${daemon_scenario_tools}
    TIMEOUT 240
    LABELS daemon)
  set_tests_properties(hil_local_daemon_${name} PROPERTIES RESOURCE_LOCK wrist_realtime)
endforeach()

# vcan0 in the UML guest, the daemon on real SocketCAN: normal operation and the interface taken
# down (uml-timing.overrides: the guest's time scale). The other cases run on the userspace bus only:
# each guest run costs a minute or more of CI time. linux.uml at a raised CPU weight, as for the
# wrist scenarios.
# Registered but disabled unless LAPROB_HIL_DAEMON_VCAN is on: on this 2-core VM the guest does not
# carry the arm link (README.md here, "vcan"): the arm simulator's FRI session needs 90 % of its
# answers within its 10 ms send period, and every guest run so far (15 of 15, host load 6-12)
# lost it within seconds of commanding; the runs end inconclusive (exit 4), not failed.
option(LAPROB_HIL_DAEMON_VCAN "Run the daemon scenarios on vcan0 in the UML guest (hil_vcan_daemon_*)" OFF)
foreach(scenario normal bus-off)
  string(REPLACE "-" "_" name ${scenario})
  laprob_add_uml_test(hil_vcan_daemon_${name}
    COMMAND ${daemon_scenario} ${scenario} socketcan:vcan0 ${daemon_scenario_tools}
    TIMEOUT 480
    LABELS daemon)
  set_tests_properties(hil_vcan_daemon_${name} PROPERTIES
    RESOURCE_LOCK "uml;wrist_realtime"
    ENVIRONMENT "LAPROB_UML_LINUX=${PROJECT_SOURCE_DIR}/hil/wrist_node/uml-priority")
  if(NOT LAPROB_HIL_DAEMON_VCAN)
    set_tests_properties(hil_vcan_daemon_${name} PROPERTIES DISABLED TRUE)
  endif()
endforeach()

# The main job, as the README runs it, over real UDP loopback (a short run).
add_test(NAME daemon_main_job_udp
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/main_job_test.sh ${PROJECT_SOURCE_DIR}/scripts/run-sim ${CMAKE_BINARY_DIR}
          ${CMAKE_BINARY_DIR}/daemon-main-job)
set_tests_properties(daemon_main_job_udp PROPERTIES LABELS daemon TIMEOUT 300 RESOURCE_LOCK wrist_realtime)
