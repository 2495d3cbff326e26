# laprob_protocol: the CAN message set shared by the wrist firmware and the host.
# Header-only, freestanding C++17 (no heap, no exceptions, no RTTI); see protocol/README.md.
add_library(laprob_protocol INTERFACE)
target_include_directories(laprob_protocol INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(laprob_protocol INTERFACE cxx_std_17)

# Host-only helpers (the DBC writer) for the tools and the tests.
add_library(laprob_protocol_dbc INTERFACE)
target_include_directories(laprob_protocol_dbc INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_link_libraries(laprob_protocol_dbc INTERFACE laprob_protocol)

# laprob_gen_dbc: prints protocol/laprob.dbc from the message table (scripts/gen-dbc runs it).
add_executable(laprob_gen_dbc tools/gen_dbc.cpp)
target_link_libraries(laprob_gen_dbc PRIVATE laprob_protocol_dbc)
laprob_warnings(laprob_gen_dbc)

# laprob_bus_load: prints the worst-case bus-load budget of the default schedule.
add_executable(laprob_bus_load tools/bus_load.cpp)
target_link_libraries(laprob_bus_load PRIVATE laprob_protocol)
laprob_warnings(laprob_bus_load)
