# The wire protocol: one table (include/cmpc_hal/can_protocol.hpp) drives codec, E2E and the DBC.
# Freestanding-friendly: no heap, no exceptions, no RTTI, no OS, no libm.
add_library(cmpc_can_protocol STATIC src/can_protocol.cpp src/protocol_filters.cpp src/plan_assembler.cpp)
add_library(cmpc::can_protocol ALIAS cmpc_can_protocol)
target_include_directories(cmpc_can_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_can_protocol PUBLIC cmpc::hal)
target_compile_options(cmpc_can_protocol PRIVATE -fno-exceptions -fno-rtti)
