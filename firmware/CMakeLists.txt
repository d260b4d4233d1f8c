# firmware/: the fixed-rate loop behind the HAL (core + hal interfaces + protocol only; no OS,
# no heap after start-up, no exceptions). firmware/linux/ is the Linux runner cmpc-fw.
add_library(cmpc_firmware STATIC src/fusion.cpp)
add_library(cmpc::firmware ALIAS cmpc_firmware)
target_include_directories(cmpc_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_firmware PUBLIC cmpc::core cmpc::hal cmpc::can_protocol)
target_compile_options(cmpc_firmware PRIVATE -fno-exceptions -fno-rtti)

if(CMPC_BUILD_TOOLS AND CMAKE_SYSTEM_NAME STREQUAL "Linux" AND TARGET cmpc::hal_linux)
  add_subdirectory(linux)
endif()
