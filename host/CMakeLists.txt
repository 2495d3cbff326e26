# The host side: daemon, transports, arm link, telemetry and command-line tools.
add_executable(laprob_kinematics_walkthrough tools/kinematics_walkthrough.cpp)
target_link_libraries(laprob_kinematics_walkthrough PRIVATE laprob_common fmt::fmt)
laprob_warnings(laprob_kinematics_walkthrough)
if(LAPROB_BUILD_TESTS)
  # Solves the representative targets and refuses the singular ones (exit status says so).
  add_test(NAME kinematics_walkthrough COMMAND laprob_kinematics_walkthrough)
  set_tests_properties(kinematics_walkthrough PROPERTIES LABELS kinematics)
endif()

# The host's parts, in dependency order (a part folder is added when it is present).
foreach(part can config telemetry wrist_link fri teleop daemon)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
