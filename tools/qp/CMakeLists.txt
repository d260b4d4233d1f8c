# The QP exchange format library (host-only: heap, iostreams) and the cmpc-qp tool.
add_library(cmpc_qp_io STATIC
  src/qp_text_format.cpp
  src/qp_family.cpp
  src/general_kkt.cpp)
add_library(cmpc::qp_io ALIAS cmpc_qp_io)
target_include_directories(cmpc_qp_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_qp_io PUBLIC cmpc::core cmpc::tools_common)

find_package(CLI11 CONFIG QUIET)
if(CLI11_FOUND)
  add_executable(cmpc-qp src/cmpc_qp_main.cpp)
  target_link_libraries(cmpc-qp PRIVATE cmpc_qp_io CLI11::CLI11)
else()
  message(STATUS "CLI11 not found: cmpc-qp is not built")
endif()
