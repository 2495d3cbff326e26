# Cross-compiles the float instantiation of the protocol for the Cortex-M4F (hard-float,
# single-precision FPU) and fails if the object needs any double-precision helper.
# Arguments: GXX, NM, SOURCE, INCLUDE, OUTPUT, FLAGS (a list).
execute_process(
  COMMAND ${GXX} -std=c++17 -O2 -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
          -ffreestanding -fno-threadsafe-statics ${FLAGS} -I${INCLUDE} -c ${SOURCE} -o ${OUTPUT}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "arm-none-eabi-g++ failed:\n${out}${err}")
endif()
execute_process(COMMAND ${NM} -u ${OUTPUT} RESULT_VARIABLE rc OUTPUT_VARIABLE syms)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "arm-none-eabi-nm failed")
endif()
string(REGEX MATCHALL "__aeabi_d[a-z0-9]+|__aeabi_[a-z0-9]+2d" doubles "${syms}")
if(doubles)
  message(FATAL_ERROR "float instantiation uses double arithmetic: ${doubles}")
endif()
message(STATUS "Cortex-M4F float instantiation: no double-precision helpers. Undefined: ${syms}")
