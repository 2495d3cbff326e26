# laprob_firmware_sim: the host simulation port -- a freestanding float plant of the three linear
# motors, a simulated board (the seam), and the shared self-test scenario. Freestanding like the
# core: the Cortex-M4F image links it to run the self-test in QEMU.

add_library(laprob_firmware_sim STATIC
  src/plant.cpp
  src/selftest.cpp
)
target_include_directories(laprob_firmware_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_firmware_sim PUBLIC laprob_firmware_core)
target_compile_options(laprob_firmware_sim PRIVATE -fno-exceptions -fno-rtti)
if(COMMAND laprob_firmware_warnings)
  laprob_firmware_warnings(laprob_firmware_sim)
else()
  target_compile_options(laprob_firmware_sim PRIVATE
    -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion
    -Wdouble-promotion -Wfloat-conversion)
endif()

# Host-only: the instruction-count harness (run under callgrind by step_cost.sh).
if(NOT CMAKE_CROSSCOMPILING)
  add_executable(laprob_firmware_step_cost src/step_cost_main.cpp)
  target_link_libraries(laprob_firmware_step_cost PRIVATE laprob_firmware_sim)
  target_compile_options(laprob_firmware_step_cost PRIVATE -fno-exceptions -fno-rtti)
  if(COMMAND laprob_firmware_warnings)
    laprob_firmware_warnings(laprob_firmware_step_cost)
  endif()
  # The budget check (10 kHz step < 2000, 1 kHz step < 20000 instructions) as a CTest test.
  find_program(LAPROB_VALGRIND valgrind)
  if(LAPROB_BUILD_TESTS AND LAPROB_VALGRIND)
    add_test(NAME firmware_step_cost_budget
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/step_cost.sh $<TARGET_FILE:laprob_firmware_step_cost> 10000 1000)
    set_tests_properties(firmware_step_cost_budget PROPERTIES LABELS "firmware;cost" TIMEOUT 300)
  endif()
endif()
