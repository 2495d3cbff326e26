# laprob_can: CAN transports behind one interface (laprob/can/transport.hpp), opened by a spec string:
#   socketcan:<ifname>  Linux raw CAN socket (CAN FD, filters, error frames, kernel timestamps)
#   local:<name>        userspace bus between processes of this machine (kernels without CAN)
add_library(laprob_can
  src/frame.cpp
  src/filter.cpp
  src/event.cpp
  src/spec.cpp
  src/candump_format.cpp
  src/socketcan.cpp
  src/local_bus.cpp
  src/open.cpp
)
add_library(laprob::can ALIAS laprob_can)
target_include_directories(laprob_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_can PRIVATE fmt::fmt)
target_compile_features(laprob_can PUBLIC cxx_std_17)
laprob_warnings(laprob_can)

# candump / cansend for either transport (the local bus has no can-utils).
foreach(tool can_dump can_send)
  add_executable(laprob_${tool} tools/${tool}.cpp)
  target_link_libraries(laprob_${tool} PRIVATE laprob_can fmt::fmt)
  laprob_warnings(laprob_${tool})
endforeach()
