# laprob_wrist_link: the host's driver of one wrist node over a laprob::can::Transport (setpoint
# guard, E2E send/receive, node state, loss and restart detection, home-then-enable procedure),
# and laprob_wrist_client, the test client that drives a wrist node through a trajectory.
add_library(laprob_wrist_link
  src/setpoint_guard.cpp
  src/event.cpp
  src/wrist_link.cpp
  src/home_enable.cpp
)
add_library(laprob::wrist_link ALIAS laprob_wrist_link)
target_include_directories(laprob_wrist_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_wrist_link PUBLIC laprob_can laprob_protocol PRIVATE fmt::fmt)
target_compile_features(laprob_wrist_link PUBLIC cxx_std_17)
laprob_warnings(laprob_wrist_link)

add_executable(laprob_wrist_client tools/wrist_client.cpp tools/trajectory.cpp tools/latency.cpp)
target_link_libraries(laprob_wrist_client PRIVATE laprob_wrist_link fmt::fmt)
laprob_warnings(laprob_wrist_client)
