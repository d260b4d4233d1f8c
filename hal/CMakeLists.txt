# hal/: the interfaces (this target) and one sibling library per backend. Nothing here knows core.
add_library(cmpc_hal INTERFACE)
add_library(cmpc::hal ALIAS cmpc_hal)
target_include_directories(cmpc_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(cmpc_hal INTERFACE cxx_std_17)

# Linux backends (SocketCAN, CLOCK_MONOTONIC).
if(CMAKE_SYSTEM_NAME STREQUAL "Linux" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/linux/CMakeLists.txt)
  add_subdirectory(linux)
endif()
