# laprob_fri: the arm link. FRI 1.x wire codec (byte-compatible with the robot controller's
# protobuf / nanopb encoding), datagram transports (UDP, in-memory pipe), the per-cycle command
# guard and the FRI client state machine with link statistics. See README.md.
add_library(laprob_fri
  src/names.cpp
  src/codec_encode.cpp
  src/codec_decode.cpp
  src/transport.cpp
  src/command_guard.cpp
  src/link_statistics.cpp
  src/client.cpp
)
add_library(laprob::fri ALIAS laprob_fri)
target_include_directories(laprob_fri PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_fri PUBLIC laprob_common PRIVATE fmt::fmt)
target_compile_features(laprob_fri PUBLIC cxx_std_17)
laprob_warnings(laprob_fri)
