# The in-memory bus and fake clock: deterministic, seeded faults, fixed capacity, no heap.
add_library(cmpc_hal_memory STATIC src/memory_bus.cpp)
add_library(cmpc::hal_memory ALIAS cmpc_hal_memory)
target_include_directories(cmpc_hal_memory PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_hal_memory PUBLIC cmpc::hal)
target_compile_options(cmpc_hal_memory PRIVATE -fno-exceptions)
