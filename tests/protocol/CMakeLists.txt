# Tests of the CAN protocol (label: protocol).

laprob_add_gtest(test_protocol
  SOURCES
    test_crc_e2e.cpp
    test_table.cpp
    test_codec.cpp
    test_receiver.cpp
    test_bus_load.cpp
    test_dbc.cpp
  LIBS laprob_protocol laprob_protocol_dbc
  LABELS protocol)
target_compile_definitions(test_protocol PRIVATE
  LAPROB_PROTOCOL_DBC_PATH="${PROJECT_SOURCE_DIR}/protocol/laprob.dbc")

# Totality of the decoder over arbitrary frames, under ASan + UBSan (trap on any UB).
laprob_add_gtest(test_protocol_totality
  SOURCES test_totality.cpp
  LIBS laprob_protocol
  LABELS protocol)
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=address,undefined -fno-sanitize-recover=all")
set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=address,undefined")
check_cxx_source_compiles("int main() { return 0; }" LAPROB_PROTOCOL_HAVE_SANITIZERS)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(LAPROB_PROTOCOL_HAVE_SANITIZERS)
  target_compile_options(test_protocol_totality PRIVATE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(test_protocol_totality PRIVATE -fsanitize=address,undefined)
endif()

# Every header compiles on its own, and the whole API instantiated with float compiles under the
# firmware's flags (plus a few stricter ones). Built as part of the test build: a warning fails it.
set(LAPROB_PROTOCOL_FIRMWARE_FLAGS
  -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor -Wconversion -Wsign-conversion
  -Wdouble-promotion -Wfloat-conversion -Wpedantic -Wold-style-cast -Wcast-qual
  -fno-exceptions -fno-rtti)
file(GLOB LAPROB_PROTOCOL_HEADERS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/protocol/include/laprob/protocol/*.hpp)
set(LAPROB_PROTOCOL_HEADER_TUS)
foreach(header ${LAPROB_PROTOCOL_HEADERS})
  get_filename_component(stem ${header} NAME_WE)
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_alone/${stem}.cpp)
  file(GENERATE OUTPUT ${tu} CONTENT
    "// Generated: ${stem}.hpp must compile on its own.\n#include \"laprob/protocol/${stem}.hpp\"\n#include \"laprob/protocol/${stem}.hpp\"\n")
  list(APPEND LAPROB_PROTOCOL_HEADER_TUS ${tu})
endforeach()
add_library(laprob_protocol_firmware_check OBJECT
  firmware_flags_check.cpp ${LAPROB_PROTOCOL_HEADER_TUS})
target_link_libraries(laprob_protocol_firmware_check PRIVATE laprob_protocol)
target_compile_options(laprob_protocol_firmware_check PRIVATE ${LAPROB_PROTOCOL_FIRMWARE_FLAGS})
# Make the check part of the test build, so `ctest -L protocol` needs it to have compiled.
add_dependencies(test_protocol laprob_protocol_firmware_check)

# Same float instantiation cross-compiled for the Cortex-M4F, when the cross compiler is installed:
# no double-precision soft-float helper (__aeabi_d*) may be referenced.
find_program(LAPROB_PROTOCOL_ARM_GXX arm-none-eabi-g++)
find_program(LAPROB_PROTOCOL_ARM_NM arm-none-eabi-nm)
if(LAPROB_PROTOCOL_ARM_GXX AND LAPROB_PROTOCOL_ARM_NM)
  add_test(NAME protocol.cortex_m4_float_only
    COMMAND ${CMAKE_COMMAND}
      -DGXX=${LAPROB_PROTOCOL_ARM_GXX} -DNM=${LAPROB_PROTOCOL_ARM_NM}
      -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/firmware_flags_check.cpp
      -DINCLUDE=${PROJECT_SOURCE_DIR}/protocol/include
      -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/firmware_flags_check_m4.o
      "-DFLAGS=${LAPROB_PROTOCOL_FIRMWARE_FLAGS}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_m4_float_only.cmake)
  set_tests_properties(protocol.cortex_m4_float_only PROPERTIES LABELS protocol TIMEOUT 120)
endif()

# The committed DBC equals the generator's output, byte for byte (also checked inside test_protocol,
# this one runs the real executable).
add_test(NAME protocol.dbc_matches_generator
  COMMAND laprob_gen_dbc --check ${PROJECT_SOURCE_DIR}/protocol/laprob.dbc)
set_tests_properties(protocol.dbc_matches_generator PROPERTIES LABELS protocol)

# The bus-load tool runs and reports the default schedule under 50 % (exit status 0).
add_test(NAME protocol.bus_load_tool COMMAND laprob_bus_load)
set_tests_properties(protocol.bus_load_tool PROPERTIES LABELS protocol
  PASS_REGULAR_EXPRESSION "load 45\\.86 %")
