# The wrist model: freestanding (no Eigen, no heap), templated on the scalar.
# Shared by the firmware (float) and the host (double).
add_library(laprob_wrist_model INTERFACE)
target_include_directories(laprob_wrist_model INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(laprob_wrist_model INTERFACE cxx_std_17)

# Host-side kinematics: the virtual instrument, the iiwa 7 R800, the RCM chain.
# Pure functions over fixed-size Eigen types, no I/O.
set(LAPROB_COMMON_SOURCES)
foreach(src vlri.cpp iiwa7.cpp rcm_chain.cpp exact_instrument.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${src})
    list(APPEND LAPROB_COMMON_SOURCES src/${src})
  endif()
endforeach()
add_library(laprob_common STATIC ${LAPROB_COMMON_SOURCES})
target_include_directories(laprob_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_common PUBLIC Eigen3::Eigen laprob_wrist_model)
target_compile_features(laprob_common PUBLIC cxx_std_17)
laprob_warnings(laprob_common)
