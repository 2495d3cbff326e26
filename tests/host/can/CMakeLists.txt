# laprob_can: pure functions, and the local: bus with the transport conformance suite (label can).
laprob_add_gtest(test_can_basics
  SOURCES test_can_basics.cpp
  LIBS laprob_can
  LABELS can)

laprob_add_gtest(test_can_local
  SOURCES test_local_bus.cpp transport_conformance.cpp local_conformance.cpp
  LIBS laprob_can
  LABELS can)

# The same conformance suite plus SocketCAN-only cases, for vcan0 inside the UML guest. Not a CTest
# test of its own (this kernel has no CAN): hil/CMakeLists.txt runs it through hil/uml/run-in-uml.
add_executable(test_can_socketcan_guest
  transport_conformance.cpp socketcan_conformance.cpp test_socketcan_guest.cpp)
target_link_libraries(test_can_socketcan_guest PRIVATE laprob_can GTest::gtest GTest::gtest_main)
laprob_warnings(test_can_socketcan_guest)
