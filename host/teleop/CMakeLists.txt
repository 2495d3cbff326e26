# laprob_teleop: the teleoperation pipeline of the daemon.
#   wire + decoder   master / status datagrams (wire.hpp documents the layout), replay window, session nonce
#   auth             HMAC-SHA-512-256 (libsodium) with a pre-shared key file (auth.hpp)
#   udp + link       non-blocking UDP receiver (daemon) and sender (console), loopback by default
#   pipeline         per-cycle mapping: clutch, scaling, alignment gate, tremor filter, guards
#   scripted operator a simulated hand on the master, and its executable for the main job
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

add_library(laprob_teleop STATIC
  src/wire.cpp
  src/auth.cpp
  src/decoder.cpp
  src/udp.cpp
  src/master_link.cpp
  src/names.cpp
  src/tremor_filter.cpp
  src/guards.cpp
  src/pipeline.cpp
  src/scripted_operator.cpp
)
add_library(laprob::teleop ALIAS laprob_teleop)
target_include_directories(laprob_teleop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(laprob_teleop PUBLIC laprob_common Eigen3::Eigen PRIVATE PkgConfig::SODIUM)
target_compile_features(laprob_teleop PUBLIC cxx_std_17)
laprob_warnings(laprob_teleop)

# laprob_scripted_operator --target 127.0.0.1:PORT --key-file K --seed N --duration-s T: the default
# script, paced in real time, sent over UDP (signed); aligns on the status the daemon sends back.
add_executable(laprob_scripted_operator tools/scripted_operator_main.cpp)
target_link_libraries(laprob_scripted_operator PRIVATE laprob_teleop fmt::fmt)
laprob_warnings(laprob_scripted_operator)

# laprob_keygen PATH: a new pre-shared master-link key (32 random bytes, mode 0600).
add_executable(laprob_keygen tools/keygen_main.cpp)
target_link_libraries(laprob_keygen PRIVATE laprob_teleop fmt::fmt)
laprob_warnings(laprob_keygen)
