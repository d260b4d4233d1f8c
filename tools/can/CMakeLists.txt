# Host-side CAN tooling: the candump log library (used by the simulator-in-the-loop and replay
# tools too), the DBC generator and the cmpc-can tool.
add_library(cmpc_candump STATIC src/candump.cpp)
add_library(cmpc::candump ALIAS cmpc_candump)
target_include_directories(cmpc_candump PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_candump PUBLIC cmpc::hal PRIVATE cmpc::tools_common)

add_library(cmpc_can_dbc STATIC src/dbc.cpp src/signal_format.cpp)
add_library(cmpc::can_dbc ALIAS cmpc_can_dbc)
target_include_directories(cmpc_can_dbc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_can_dbc PUBLIC cmpc::can_protocol)

find_package(CLI11 CONFIG QUIET)
if(CLI11_FOUND)
  add_executable(cmpc-can src/cmpc_can_main.cpp src/monitor.cpp)
  target_link_libraries(cmpc-can PRIVATE cmpc_candump cmpc_can_dbc cmpc::can_protocol cmpc::hal_linux cmpc::tools_common CLI11::CLI11)
else()
  message(STATUS "CLI11 not found: cmpc-can is not built")
endif()
