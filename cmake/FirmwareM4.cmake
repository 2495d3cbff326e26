# The Cortex-M4F firmware image, built from the host build (included by firmware/CMakeLists.txt
# when LAPROB_BUILD_FIRMWARE_M4 is ON).
#
#  * laprob_firmware_m4: an ExternalProject that configures the standalone cross project
#    firmware/ports/cortex_m4 with cmake/arm-none-eabi.cmake and builds it as part of the normal
#    `cmake --build`. BUILD_ALWAYS: the inner Ninja build runs every time, so edits to the core,
#    the plant or the port are picked up (it is a no-op when nothing changed).
#    Output: <build>/firmware-m4/laprob_m4_selftest.elf and laprob_m4_selftest.size.txt.
#  * CTest test firmware_cortex_m4_qemu (label firmware): boots that ELF in
#    qemu-system-arm -M mps2-an386 and passes only if QEMU exits 0 AND the image printed
#    "selftest: PASS" (firmware/ports/cortex_m4/run-qemu.sh checks both). It builds nothing.

include(ExternalProject)

set(LAPROB_M4_SOURCE_DIR ${PROJECT_SOURCE_DIR}/firmware/ports/cortex_m4)
set(LAPROB_M4_TOOLCHAIN_FILE ${PROJECT_SOURCE_DIR}/cmake/arm-none-eabi.cmake)
set(LAPROB_M4_BINARY_DIR ${CMAKE_BINARY_DIR}/firmware-m4)
set(LAPROB_M4_ELF ${LAPROB_M4_BINARY_DIR}/laprob_m4_selftest.elf)
set(LAPROB_M4_SIZE_FILE ${LAPROB_M4_BINARY_DIR}/laprob_m4_selftest.size.txt)

find_program(LAPROB_ARM_NONE_EABI_GXX arm-none-eabi-g++)
if(NOT LAPROB_ARM_NONE_EABI_GXX)
  message(FATAL_ERROR
    "LAPROB_BUILD_FIRMWARE_M4 is ON but arm-none-eabi-g++ was not found.\n"
    "Install the Cortex-M4F cross toolchain and QEMU with:\n"
    "    sudo scripts/install-deps.sh\n"
    "(Debian packages gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib "
    "qemu-system-arm), or configure with -DLAPROB_BUILD_FIRMWARE_M4=OFF to skip the firmware image.")
endif()

set(LAPROB_M4_STACK_BYTES 4096 CACHE STRING "Main stack of the Cortex-M4F image (bytes)")

# The cross build must not inherit host compiler settings from the environment (e.g. CXXFLAGS
# with sanitizers): configure it with those variables unset.
ExternalProject_Add(laprob_firmware_m4
  SOURCE_DIR ${LAPROB_M4_SOURCE_DIR}
  BINARY_DIR ${LAPROB_M4_BINARY_DIR}
  PREFIX ${CMAKE_BINARY_DIR}/firmware-m4-ep
  CONFIGURE_COMMAND
    ${CMAKE_COMMAND} -E env --unset=CC --unset=CXX --unset=CFLAGS --unset=CXXFLAGS
                            --unset=CPPFLAGS --unset=LDFLAGS
    ${CMAKE_COMMAND} -S ${LAPROB_M4_SOURCE_DIR} -B ${LAPROB_M4_BINARY_DIR}
                     -G ${CMAKE_GENERATOR}
                     -DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                     -DCMAKE_TOOLCHAIN_FILE=${LAPROB_M4_TOOLCHAIN_FILE}
                     -DCMAKE_BUILD_TYPE=Release
                     -DLAPROB_M4_STACK_BYTES=${LAPROB_M4_STACK_BYTES}
  BUILD_COMMAND ${CMAKE_COMMAND} --build ${LAPROB_M4_BINARY_DIR}
  INSTALL_COMMAND ""
  TEST_COMMAND ""
  BUILD_ALWAYS TRUE
  BUILD_BYPRODUCTS ${LAPROB_M4_ELF} ${LAPROB_M4_SIZE_FILE})
# (The inner build re-runs its own configure when its CMakeLists, the core's or the sim's
# CMakeLists, or the toolchain file change; the outer configure step re-runs when the
# arguments above change.)

# The QEMU self-test. A missing QEMU is a test FAILURE with a clear message, never a skip.
find_program(LAPROB_QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT LAPROB_QEMU_SYSTEM_ARM)
  message(WARNING "qemu-system-arm not found: the test firmware_cortex_m4_qemu will fail. "
                  "Install it with: sudo scripts/install-deps.sh")
endif()
add_test(NAME firmware_cortex_m4_qemu
  COMMAND bash ${LAPROB_M4_SOURCE_DIR}/run-qemu.sh
          --qemu ${LAPROB_QEMU_SYSTEM_ARM} --timeout 60 ${LAPROB_M4_ELF})
set_tests_properties(firmware_cortex_m4_qemu PROPERTIES
  LABELS firmware
  TIMEOUT 90
  # The wrapper's exit status carries the verdict (QEMU exit 0 AND "selftest: PASS"); these
  # only add that a FAIL line or a fault report can never pass.
  FAIL_REGULAR_EXPRESSION "selftest: FAIL;FAULT: ")
