# The host side: daemon, transports, arm link, telemetry and command-line tools.
add_executable(laprob_kinematics_walkthrough tools/kinematics_walkthrough.cpp)
target_link_libraries(laprob_kinematics_walkthrough PRIVATE laprob_common fmt::fmt)
laprob_warnings(laprob_kinematics_walkthrough)
add_subdirectory(can)
