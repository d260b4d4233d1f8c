# The controller core: header-only, fixed-size, no heap, no exceptions, no RTTI.
add_library(cmpc_core INTERFACE)
add_library(cmpc::core ALIAS cmpc_core)
target_include_directories(cmpc_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_core INTERFACE Eigen3::Eigen)
# EIGEN_NO_MALLOC makes any Eigen heap allocation an assertion failure; EIGEN_MPL2_ONLY keeps the
# licence clean for firmware users.
target_compile_definitions(cmpc_core INTERFACE EIGEN_NO_MALLOC EIGEN_MPL2_ONLY)

# A translation unit compiled the way a bare-metal port compiles the core: no exceptions, no RTTI.
# It instantiates every controller template, so a core header that needs either fails to build.
add_library(cmpc_core_freestanding_check STATIC src/core_instantiations.cpp)
target_link_libraries(cmpc_core_freestanding_check PRIVATE cmpc_core)
target_compile_options(cmpc_core_freestanding_check PRIVATE -fno-exceptions -fno-rtti)
