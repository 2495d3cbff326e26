# CMake toolchain file: bare-metal Cortex-M4F (ARMv7E-M, single-precision FPv4 FPU, hard-float ABI)
# with Debian's gcc-arm-none-eabi + libnewlib-arm-none-eabi + libstdc++-arm-none-eabi-newlib.
#
#   cmake -S firmware/ports/cortex_m4 -B build/m4 -G Ninja \
#         -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake
#
# Only the CPU/ABI selection lives here (it must reach every compile AND link step, including
# CMake's own compiler checks, so that the right multilib -- thumb/v7e-m+fp/hard -- is chosen).
# Project policy (optimisation, sections, no exceptions/RTTI, warnings) lives in the project.

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(LAPROB_ARM_TOOLCHAIN_PREFIX "arm-none-eabi-" CACHE STRING "Prefix of the bare-metal Arm GNU tools")

find_program(CMAKE_C_COMPILER   ${LAPROB_ARM_TOOLCHAIN_PREFIX}gcc)
find_program(CMAKE_CXX_COMPILER ${LAPROB_ARM_TOOLCHAIN_PREFIX}g++)
find_program(CMAKE_OBJCOPY      ${LAPROB_ARM_TOOLCHAIN_PREFIX}objcopy)
find_program(CMAKE_SIZE         ${LAPROB_ARM_TOOLCHAIN_PREFIX}size)
if(NOT CMAKE_CXX_COMPILER)
  message(FATAL_ERROR
    "arm-none-eabi.cmake: ${LAPROB_ARM_TOOLCHAIN_PREFIX}g++ not found. Install the cross toolchain "
    "with: sudo scripts/install-deps.sh (gcc-arm-none-eabi, libnewlib-arm-none-eabi, "
    "libstdc++-arm-none-eabi-newlib)")
endif()
set(CMAKE_ASM_COMPILER ${CMAKE_C_COMPILER})

# Nothing can be linked and run before the project supplies its startup code and linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(LAPROB_M4_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT   "${LAPROB_M4_CPU_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "${LAPROB_M4_CPU_FLAGS}")
set(CMAKE_ASM_FLAGS_INIT "${LAPROB_M4_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${LAPROB_M4_CPU_FLAGS}")

# Never pick up host headers or libraries.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
