# hal/: the interfaces (this target) and one sibling library per backend. Nothing here knows core.
add_library(cmpc_hal INTERFACE)
add_library(cmpc::hal ALIAS cmpc_hal)
target_include_directories(cmpc_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(cmpc_hal INTERFACE cxx_std_17)

foreach(backend protocol memory baremetal linux)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${backend}/CMakeLists.txt)
    add_subdirectory(${backend})
  endif()
endforeach()
