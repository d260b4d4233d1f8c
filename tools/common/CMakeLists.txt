# Header-only helpers shared by the host tools and the test suites (not by core or firmware).
add_library(cmpc_tools_common INTERFACE)
add_library(cmpc::tools_common ALIAS cmpc_tools_common)
target_include_directories(cmpc_tools_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
