# Header-only helpers shared by the host tools and the test suites (not by core or firmware).
add_library(cmpc_tools_common INTERFACE)
add_library(cmpc::tools_common ALIAS cmpc_tools_common)
# core/include for cmpc/supported_sizes.hpp only (horizons.hpp re-exports its list).
target_include_directories(cmpc_tools_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/core/include)

# The planner node of the host tools (issue 18): scripted footstep scenarios sent as plan messages.
add_library(cmpc_planner STATIC src/planner_script.cpp src/planner_node.cpp)
add_library(cmpc::planner ALIAS cmpc_planner)
target_link_libraries(cmpc_planner PUBLIC cmpc::tools_common cmpc::core cmpc::can_protocol)
