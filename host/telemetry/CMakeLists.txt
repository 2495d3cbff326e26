# Telemetry over LCM (README.md here): the laprob LCM types (lcmtypes/*.lcm, the single source), their
# generated C++ headers (laprob_lcmtypes) and Java classes (laprob_lcmtypes.jar, for lcm-spy), the
# publisher library (laprob_telemetry) and the tools (laprob_log2csv, laprob_telemetry_demo).

# --- LCM -------------------------------------------------------------------------------------------
# Debian's lcm.pc says "Requires: glib-2.0 gthread-2.0", whose .pc files come with libglib2.0-dev,
# which liblcm-dev does not depend on. The LCM headers need no glib, so without libglib2.0-dev the
# library is found directly instead.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM QUIET IMPORTED_TARGET lcm)
add_library(laprob_lcm INTERFACE)
if(LCM_FOUND)
  target_link_libraries(laprob_lcm INTERFACE PkgConfig::LCM)
else()
  find_path(LAPROB_LCM_INCLUDE_DIR lcm/lcm-cpp.hpp)
  find_library(LAPROB_LCM_LIBRARY lcm)
  if(NOT LAPROB_LCM_INCLUDE_DIR OR NOT LAPROB_LCM_LIBRARY)
    message(FATAL_ERROR "telemetry: LCM not found: install liblcm-dev (scripts/install-deps.sh)")
  endif()
  message(STATUS "telemetry: pkg-config cannot resolve lcm.pc (libglib2.0-dev missing); "
                 "using ${LAPROB_LCM_LIBRARY}")
  target_include_directories(laprob_lcm SYSTEM INTERFACE ${LAPROB_LCM_INCLUDE_DIR})
  target_link_libraries(laprob_lcm INTERFACE ${LAPROB_LCM_LIBRARY})
endif()

find_program(LAPROB_LCM_GEN lcm-gen REQUIRED)
find_package(Python3 COMPONENTS Interpreter REQUIRED)
find_package(Java 11 COMPONENTS Development REQUIRED)
find_package(Threads REQUIRED)
find_file(LAPROB_LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH REQUIRED)

# --- the types -------------------------------------------------------------------------------------
# One struct per file, named as the file.
set(lcm_names lcmt_event lcmt_link_stats lcmt_loop_stats lcmt_master_state lcmt_robot_state
              lcmt_wrench_estimate)
set(lcm_files "")
set(lcm_headers "")
set(lcm_java "")
set(lcm_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes/cpp)
set(lcm_java_dir ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes/java)
set(lcm_class_dir ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes/classes)
foreach(n ${lcm_names})
  list(APPEND lcm_files ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/${n}.lcm)
  list(APPEND lcm_headers ${lcm_gen_dir}/laprob/${n}.hpp)
  list(APPEND lcm_java ${lcm_java_dir}/laprob/${n}.java)
endforeach()
set(lcm_fields_header ${lcm_gen_dir}/laprob/telemetry/lcmt_fields.hpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes)

add_custom_command(
  OUTPUT ${lcm_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${lcm_gen_dir}
  COMMAND ${LAPROB_LCM_GEN} -x --cpp-std=c++11 --cpp-hpath ${lcm_gen_dir} ${lcm_files}
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen -x: laprob LCM types (C++)"
  VERBATIM)
add_custom_command(
  OUTPUT ${lcm_fields_header}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${lcm_gen_dir}/laprob/telemetry
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/codegen/lcm_fields.py
          --out ${lcm_fields_header} ${lcm_files}
  DEPENDS ${lcm_files} ${CMAKE_CURRENT_SOURCE_DIR}/codegen/lcm_fields.py
  COMMENT "lcm_fields.py: field visitors of the laprob LCM types"
  VERBATIM)

# laprob_lcmtypes: the generated headers (include dir, SYSTEM: lcm-gen's code is not warning-clean)
# and LCM. #include "laprob/telemetry/lcmtypes.hpp" for all of them.
add_library(laprob_lcmtypes STATIC src/lcmtypes.cpp ${lcm_headers} ${lcm_fields_header})
add_library(laprob::lcmtypes ALIAS laprob_lcmtypes)
target_include_directories(laprob_lcmtypes SYSTEM PUBLIC ${lcm_gen_dir})
target_include_directories(laprob_lcmtypes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_lcmtypes PUBLIC laprob_lcm)
target_compile_features(laprob_lcmtypes PUBLIC cxx_std_17)
laprob_warnings(laprob_lcmtypes)

# laprob_lcmtypes.jar: the Java classes, for lcm-spy (scripts/lcm-spy puts it on the class path).
set(LAPROB_LCMTYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/laprob_lcmtypes.jar CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${LAPROB_LCMTYPES_JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${lcm_java_dir} ${lcm_class_dir}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${lcm_java_dir} ${lcm_class_dir}
  COMMAND ${LAPROB_LCM_GEN} -j --jpath ${lcm_java_dir} ${lcm_files}
  COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -encoding UTF-8 -cp ${LAPROB_LCM_JAR} -d ${lcm_class_dir}
          ${lcm_java}
  COMMAND ${Java_JAR_EXECUTABLE} cf ${LAPROB_LCMTYPES_JAR} -C ${lcm_class_dir} .
  DEPENDS ${lcm_files}
  COMMENT "lcm-gen -j + javac: laprob_lcmtypes.jar"
  VERBATIM)
add_custom_target(laprob_lcmtypes_jar ALL DEPENDS ${LAPROB_LCMTYPES_JAR})

# --- the publisher ---------------------------------------------------------------------------------
add_library(laprob_telemetry
  src/channels.cpp
  src/publisher.cpp
  src/csv.cpp
  src/log_to_csv.cpp
)
add_library(laprob::telemetry ALIAS laprob_telemetry)
target_include_directories(laprob_telemetry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_telemetry PUBLIC laprob_lcmtypes PRIVATE fmt::fmt Threads::Threads)
target_compile_features(laprob_telemetry PUBLIC cxx_std_17)
laprob_warnings(laprob_telemetry)

# --- tools -----------------------------------------------------------------------------------------
add_executable(laprob_log2csv tools/log2csv.cpp)
target_link_libraries(laprob_log2csv PRIVATE laprob_telemetry)
laprob_warnings(laprob_log2csv)

add_executable(laprob_telemetry_demo tools/telemetry_demo.cpp)
target_link_libraries(laprob_telemetry_demo PRIVATE laprob_telemetry fmt::fmt)
laprob_warnings(laprob_telemetry_demo)
