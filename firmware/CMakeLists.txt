# The portable wrist firmware core, its host simulation port and its Cortex-M4F port.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/CMakeLists.txt)
  add_subdirectory(core)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ports/sim/CMakeLists.txt)
  add_subdirectory(ports/sim)
endif()
# The Cortex-M4F image is a separate cross build (ExternalProject); its QEMU self-test is a CTest test.
if(LAPROB_BUILD_FIRMWARE_M4 AND EXISTS ${PROJECT_SOURCE_DIR}/cmake/FirmwareM4.cmake)
  include(FirmwareM4)
endif()
