# Telemetry over LCM (host/telemetry): labels daemon + telemetry.
set(tlm_labels "daemon;telemetry")
cmake_path(SET laprob_root NORMALIZE "${CMAKE_CURRENT_SOURCE_DIR}/../../..")
cmake_path(GET LAPROB_LCMTYPES_JAR PARENT_PATH jar_dir)       # <build>/host/telemetry
cmake_path(SET jar_build_root NORMALIZE "${jar_dir}/../..")   # <build>
find_package(Java 11 COMPONENTS Runtime Development REQUIRED)
find_package(Python3 COMPONENTS Interpreter REQUIRED)

laprob_add_gtest(test_telemetry_lcmtypes SOURCES test_lcmtypes.cpp LIBS laprob_telemetry
                 LABELS ${tlm_labels})
laprob_add_gtest(test_telemetry_publisher SOURCES test_publisher.cpp LIBS laprob_telemetry
                 LABELS ${tlm_labels})
laprob_add_gtest(test_telemetry_log2csv SOURCES test_log_to_csv.cpp LIBS laprob_telemetry
                 LABELS ${tlm_labels} arms)  # arms: the 6-joint arm's robot state (issue 9)
target_compile_definitions(test_telemetry_log2csv PRIVATE LAPROB_LOG2CSV="$<TARGET_FILE:laprob_log2csv>")
add_dependencies(test_telemetry_log2csv laprob_log2csv)

# The jar: one class per type (jar tf).
add_test(NAME telemetry.jar_contents
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_jar.sh ${Java_JAR_EXECUTABLE} ${LAPROB_LCMTYPES_JAR}
          lcmt_robot_state lcmt_wrench_estimate lcmt_loop_stats lcmt_link_stats lcmt_master_state
          lcmt_event)

# The Java classes decode what C++ publishes, the way lcm-spy finds and decodes them.
set(spy_check_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
add_custom_command(
  OUTPUT ${spy_check_dir}/LaprobSpyCheck.class
  COMMAND ${CMAKE_COMMAND} -E make_directory ${spy_check_dir}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LAPROB_LCM_JAR}:${LAPROB_LCMTYPES_JAR}
          -d ${spy_check_dir} ${CMAKE_CURRENT_SOURCE_DIR}/LaprobSpyCheck.java
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/LaprobSpyCheck.java ${LAPROB_LCMTYPES_JAR}
  COMMENT "javac LaprobSpyCheck"
  VERBATIM)
add_custom_target(laprob_telemetry_spy_check ALL DEPENDS ${spy_check_dir}/LaprobSpyCheck.class)
add_dependencies(laprob_telemetry_spy_check laprob_lcmtypes_jar)
add_test(NAME telemetry.java_decodes_cpp
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_java_decode.sh $<TARGET_FILE:laprob_telemetry_demo>
          ${Java_JAVA_EXECUTABLE} ${LAPROB_LCM_JAR}:${LAPROB_LCMTYPES_JAR}:${spy_check_dir})

# scripts/lcm-spy: class path, arguments, and lcm-spy's main class starts.
add_test(NAME telemetry.lcm_spy_script
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_lcm_spy_script.sh ${laprob_root}/scripts/lcm-spy
          ${jar_build_root})

# scripts/plot-telemetry on CSVs the test writes (python3-matplotlib is a dependency: never skipped).
add_test(NAME telemetry.plot_script
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_telemetry.py
          ${laprob_root}/scripts/plot-telemetry)

# Publisher -> file log -> laprob_log2csv -> plot-telemetry.
add_test(NAME telemetry.end_to_end
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_end_to_end.sh $<TARGET_FILE:laprob_telemetry_demo>
          $<TARGET_FILE:laprob_log2csv> ${laprob_root}/scripts/plot-telemetry)

# lcm-logger over udpm:// inside a network namespace the test creates and removes.
add_test(NAME telemetry.lcm_logger_netns
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_lcm_logger_netns.sh $<TARGET_FILE:laprob_telemetry_demo>
          $<TARGET_FILE:laprob_log2csv>)
set_tests_properties(telemetry.lcm_logger_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

set_tests_properties(telemetry.jar_contents telemetry.java_decodes_cpp telemetry.lcm_spy_script
                     telemetry.plot_script telemetry.end_to_end telemetry.lcm_logger_netns
                     PROPERTIES LABELS "${tlm_labels}")
set_tests_properties(telemetry.jar_contents telemetry.java_decodes_cpp telemetry.lcm_spy_script
                     telemetry.plot_script telemetry.end_to_end PROPERTIES TIMEOUT 120)
