# laprob_firmware_core: the portable wrist firmware core (float32, no heap, no exceptions, no RTTI).
#
# Freestanding: depends only on the INTERFACE targets laprob_wrist_model and laprob_protocol, so
# that a standalone arm-none-eabi project can add this directory after defining those two.
# Nothing host-specific (GTest, Eigen, fmt) may appear here.

set(LAPROB_FIRMWARE_CORE_SOURCES
  src/can_interface.cpp
  src/controller.cpp
  src/defaults.cpp
  src/fault.cpp
  src/force_observer.cpp
  src/kinematics.cpp
  src/pid.cpp
)

add_library(laprob_firmware_core STATIC ${LAPROB_FIRMWARE_CORE_SOURCES})
target_include_directories(laprob_firmware_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(laprob_firmware_core PUBLIC cxx_std_17)
target_link_libraries(laprob_firmware_core PUBLIC laprob_wrist_model laprob_protocol)
# The core never throws and never asks for type information, on every target.
target_compile_options(laprob_firmware_core PRIVATE -fno-exceptions -fno-rtti)

# Project warnings when built inside laprob; the same flags spelled out in a standalone build.
if(COMMAND laprob_firmware_warnings)
  laprob_firmware_warnings(laprob_firmware_core)
else()
  target_compile_options(laprob_firmware_core PRIVATE
    -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion
    -Wdouble-promotion -Wfloat-conversion)
endif()
