# laprob Cortex-M4F port: a STANDALONE cross project (it is not add_subdirectory'd by the host
# build; the host build drives it through cmake/FirmwareM4.cmake with ExternalProject).
#
# It builds the portable firmware core (firmware/core) and the freestanding plant model
# (firmware/ports/sim) for ARMv7E-M + FPv4-SP (hard-float ABI) and links them with this port's
# startup code into laprob_m4_selftest.elf, which runs the firmware self-test under QEMU:
#
#   cmake -S firmware/ports/cortex_m4 -B build/m4 -G Ninja \
#         -DCMAKE_TOOLCHAIN_FILE=$PWD/cmake/arm-none-eabi.cmake
#   cmake --build build/m4
#   qemu-system-arm -M mps2-an386 -nographic -semihosting-config enable=on,target=native \
#         -kernel build/m4/laprob_m4_selftest.elf ; echo "exit $?"
#   (or: cmake --build build/m4 --target qemu, which runs run-qemu.sh and checks the result)
#
# Facts this port relies on (checked on Debian 12: gcc-arm-none-eabi 12.2, QEMU 7.2):
#  * mps2-an386 maps 4 MiB of ZBT SSRAM1 at 0x0 (vector table, code) and 4 MiB SSRAM2&3 at
#    0x20000000 (data); see mps2_an386.ld.
#  * The FPU is off at reset: without the CPACR write in Reset_Handler the first VFP instruction
#    takes a UsageFault with CFSR.NOCP (0x00080000) -- observed in QEMU.
#  * Semihosting output (SYS_WRITE0) appears on QEMU's stderr; the process exit status is 0 for
#    SYS_EXIT(ADP_Stopped_ApplicationExit), 1 for SYS_EXIT with any other reason, and `code` for
#    SYS_EXIT_EXTENDED{ADP_Stopped_ApplicationExit, code} -- all three observed.
#  * Image exit statuses: 0 = self-test PASS, 1 = a check FAILed, 2 = fault/unexpected exception.
cmake_minimum_required(VERSION 3.25)

get_filename_component(LAPROB_REPO_ROOT ${CMAKE_CURRENT_LIST_DIR}/../../.. ABSOLUTE)
if(NOT CMAKE_TOOLCHAIN_FILE)
  set(CMAKE_TOOLCHAIN_FILE ${LAPROB_REPO_ROOT}/cmake/arm-none-eabi.cmake CACHE FILEPATH "Cross toolchain")
endif()

project(laprob_firmware_m4 VERSION 0.1.0
        DESCRIPTION "laprob wrist firmware, Cortex-M4F port (MPS2-AN386 under QEMU)"
        LANGUAGES CXX)

if(NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "arm" OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  message(FATAL_ERROR "firmware/ports/cortex_m4 is a cross project: configure it with "
                      "-DCMAKE_TOOLCHAIN_FILE=${LAPROB_REPO_ROOT}/cmake/arm-none-eabi.cmake")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

set(LAPROB_M4_STACK_BYTES 4096 CACHE STRING "Main stack reserved by the linker script (bytes, multiple of 8)")
set(LAPROB_M4_FLASH_BUDGET_BYTES 65536 CACHE STRING "Flash budget the size report compares against")
set(LAPROB_M4_RAM_BUDGET_BYTES 16384 CACHE STRING "RAM budget the size report compares against")

# One code-generation policy for every build type: the numbers we report are the -O2 numbers.
foreach(cfg DEBUG RELEASE RELWITHDEBINFO MINSIZEREL)
  set(CMAKE_CXX_FLAGS_${cfg} "")
endforeach()
# CPU/ABI flags (-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard) come from the
# toolchain file. Everything below applies to every target in this build, including the core
# and the plant added from the repo.
add_compile_options(
  -O2 -g -DNDEBUG
  -ffunction-sections -fdata-sections
  -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-asynchronous-unwind-tables
  # sqrtf() etc. become single VFP instructions instead of instruction + errno slow path:
  # nothing in the firmware reads errno.
  -fno-math-errno)

# The repo's warning policy (-Wall -Wextra -Werror -Wshadow -Wconversion ..., plus
# -Wdouble-promotion -Wfloat-conversion for firmware).
list(APPEND CMAKE_MODULE_PATH ${LAPROB_REPO_ROOT}/cmake)
include(LaprobWarnings)

# The header-only dependencies of the core, as the host build defines them.
add_library(laprob_wrist_model INTERFACE)
target_include_directories(laprob_wrist_model INTERFACE ${LAPROB_REPO_ROOT}/common/include)
target_compile_features(laprob_wrist_model INTERFACE cxx_std_17)
add_library(laprob_protocol INTERFACE)
target_include_directories(laprob_protocol INTERFACE ${LAPROB_REPO_ROOT}/protocol/include)
target_compile_features(laprob_protocol INTERFACE cxx_std_17)

# The portable core and the freestanding plant, cross-compiled. EXCLUDE_FROM_ALL: only what the
# image needs is built (host-only tools of those folders, if any, are never compiled here).
add_subdirectory(${LAPROB_REPO_ROOT}/firmware/core ${CMAKE_CURRENT_BINARY_DIR}/core EXCLUDE_FROM_ALL)
add_subdirectory(${LAPROB_REPO_ROOT}/firmware/ports/sim ${CMAKE_CURRENT_BINARY_DIR}/sim EXCLUDE_FROM_ALL)
foreach(lib laprob_firmware_core laprob_firmware_sim)
  if(NOT TARGET ${lib})
    message(FATAL_ERROR "firmware/ports/cortex_m4: target ${lib} is not defined by the repo's firmware folders")
  endif()
  # Idempotent if their own CMakeLists already applies it.
  laprob_firmware_warnings(${lib})
endforeach()

# The image.
set(LAPROB_M4_LINKER_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
add_executable(laprob_m4_selftest
  src/startup.cpp
  src/runtime.cpp
  src/semihosting.cpp
  src/main.cpp)
set_target_properties(laprob_m4_selftest PROPERTIES
  OUTPUT_NAME laprob_m4_selftest
  SUFFIX ".elf"
  # Relink (and so re-run the size report) when the linker script or the report changes.
  LINK_DEPENDS "${LAPROB_M4_LINKER_SCRIPT};${CMAKE_CURRENT_SOURCE_DIR}/cmake/m4_size_report.cmake")
target_include_directories(laprob_m4_selftest PRIVATE src)
target_link_libraries(laprob_m4_selftest PRIVATE laprob_firmware_sim laprob_firmware_core)
laprob_firmware_warnings(laprob_m4_selftest)
target_link_options(laprob_m4_selftest PRIVATE
  -nostartfiles               # startup.cpp is the start file
  --specs=nano.specs          # newlib-nano for the little libc/libm that gets linked
  --specs=rdimon.specs        # semihosting flavour of libgloss for any stray syscall
  -T${LAPROB_M4_LINKER_SCRIPT}
  -Wl,--defsym=__stack_size=${LAPROB_M4_STACK_BYTES}
  -Wl,--gc-sections
  -Wl,--print-memory-usage
  -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/laprob_m4_selftest.map,--cref)

find_program(LAPROB_ARM_SIZE NAMES ${LAPROB_ARM_TOOLCHAIN_PREFIX}size REQUIRED)
find_program(LAPROB_ARM_NM NAMES ${LAPROB_ARM_TOOLCHAIN_PREFIX}nm REQUIRED)
set(LAPROB_M4_SIZE_FILE ${CMAKE_CURRENT_BINARY_DIR}/laprob_m4_selftest.size.txt)
set(LAPROB_M4_STACK_GUARD_BYTES 32)  # the MPU guard below the stack, fixed by mps2_an386.ld
add_custom_command(TARGET laprob_m4_selftest POST_BUILD
  COMMAND ${CMAKE_COMMAND}
          -DELF=$<TARGET_FILE:laprob_m4_selftest>
          -DSIZE=${LAPROB_ARM_SIZE} -DNM=${LAPROB_ARM_NM}
          -DOUT=${LAPROB_M4_SIZE_FILE}
          -DMAP=${CMAKE_CURRENT_BINARY_DIR}/laprob_m4_selftest.map
          -DSTACK_BYTES=${LAPROB_M4_STACK_BYTES}
          -DGUARD_BYTES=${LAPROB_M4_STACK_GUARD_BYTES}
          -DFLASH_BUDGET=${LAPROB_M4_FLASH_BUDGET_BYTES}
          -DRAM_BUDGET=${LAPROB_M4_RAM_BUDGET_BYTES}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/m4_size_report.cmake
  BYPRODUCTS ${LAPROB_M4_SIZE_FILE}
  VERBATIM)

# Convenience: boot the image in QEMU and check it (same wrapper as the host build's CTest test).
add_custom_target(qemu
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-qemu.sh $<TARGET_FILE:laprob_m4_selftest>
  DEPENDS laprob_m4_selftest
  USES_TERMINAL
  VERBATIM)
