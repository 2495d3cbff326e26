# laprob_wrist_node: the simulated wrist node (firmware core + plant simulation on a CAN transport),
# its library for in-process lockstep tests, and the wrist HIL scenarios (hil/scenarios/wrist) on
# vcan inside UML (hil_vcan_*) and on the userspace bus (hil_local_*).
add_library(laprob_wrist_node_lib STATIC
  src/wrist_node.cpp
  src/realtime_pacer.cpp
  src/tissue.cpp
)
target_include_directories(laprob_wrist_node_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# frame_convert.hpp (header-only) comes with laprob_wrist_link.
target_link_libraries(laprob_wrist_node_lib PUBLIC laprob_firmware_sim laprob_can laprob_wrist_link)
laprob_warnings(laprob_wrist_node_lib)

add_executable(laprob_wrist_node src/main.cpp)
target_link_libraries(laprob_wrist_node PRIVATE laprob_wrist_node_lib fmt::fmt)
laprob_warnings(laprob_wrist_node)

# The scenario checker: a bus log (candump -L format) checked with the protocol.
set(LAPROB_WRIST_SCENARIOS ${PROJECT_SOURCE_DIR}/hil/scenarios/wrist)
add_executable(laprob_wrist_log_check ${LAPROB_WRIST_SCENARIOS}/log_check.cpp ${LAPROB_WRIST_SCENARIOS}/can_log.cpp)
find_package(CLI11 REQUIRED)
target_link_libraries(laprob_wrist_log_check PRIVATE laprob_wrist_link laprob_can laprob_protocol fmt::fmt CLI11::CLI11)
laprob_warnings(laprob_wrist_log_check)

# The wrist scenarios, each on vcan inside UML (hil_vcan_wrist_*) and on the userspace bus without
# the VM (hil_local_wrist_*). They are real-time runs of several processes: one at a time
# (RESOURCE_LOCK), so that two scenarios do not share the cores.
if(LAPROB_BUILD_TESTS)
  set(wrist_tools
    $<TARGET_FILE:laprob_wrist_node> $<TARGET_FILE:laprob_wrist_client> $<TARGET_FILE:laprob_wrist_log_check>
    $<TARGET_FILE:laprob_can_dump> $<TARGET_FILE:laprob_can_send> ${PROJECT_SOURCE_DIR}/protocol/laprob.dbc)
  foreach(scenario normal command-loss inject bus-off restart)
    string(REPLACE "-" "_" name ${scenario})
    # In the guest the scenario runs in slow motion (20 x or more, wrist_scenario.sh; a 2 s trajectory
    # there, 3 s on the host), 50-150 s, and
    # a run that the machine stalls past the watchdog is repeated (three runs at most): allow for it. linux.uml at a raised CPU weight
    # (uml-priority, through run-in-uml's LAPROB_UML_LINUX) halves that cost on a busy host.
    # The long tier (label long; scripts/test --long): on vcan, the scenarios whose subject is the
    # node and the client rather than the kernel's SocketCAN (normal motion, command loss, restart):
    # their userspace-bus twins run in every test run, and inject and bus-off (the kernel's own
    # frame and error handling) stay in it on vcan too. Keeps scripts/test (CI) under 30 minutes.
    set(tier)
    if(scenario STREQUAL "normal" OR scenario STREQUAL "command-loss" OR scenario STREQUAL "restart")
      set(tier LABELS long)
    endif()
    laprob_add_uml_test(hil_vcan_wrist_${name}
      COMMAND ${LAPROB_WRIST_SCENARIOS}/wrist_scenario.sh ${scenario} socketcan:vcan0 ${wrist_tools}
      TIMEOUT 600 ${tier})
    set_tests_properties(hil_vcan_wrist_${name} PROPERTIES
      RESOURCE_LOCK "uml;wrist_realtime"
      ENVIRONMENT "LAPROB_UML_LINUX=${CMAKE_CURRENT_SOURCE_DIR}/uml-priority")
    laprob_add_hil_host_test(hil_local_wrist_${name}
      COMMAND ${LAPROB_WRIST_SCENARIOS}/wrist_scenario.sh ${scenario} local:auto ${wrist_tools}
      TIMEOUT 90)
    set_tests_properties(hil_local_wrist_${name} PROPERTIES RESOURCE_LOCK wrist_realtime)
  endforeach()
endif()
