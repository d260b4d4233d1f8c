# Linux backends of the HAL: SocketCAN (CAN_RAW) and CLOCK_MONOTONIC. Only kernel UAPI headers
# and libc, so this builds on any Linux machine whether or not its kernel has CAN; skipped for
# other systems (bare-metal cross builds).
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
add_library(cmpc_hal_linux STATIC src/socketcan_bus.cpp src/can_link.cpp src/linux_clock.cpp)
add_library(cmpc::hal_linux ALIAS cmpc_hal_linux)
target_include_directories(cmpc_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_hal_linux PUBLIC cmpc::hal)
