# Host-side programs. They may use the heap, exceptions and the usual -dev libraries at their edges;
# the controller code they run is core's, unchanged.
foreach(tool_dir qp sim can plant sil replay physics)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool_dir}/CMakeLists.txt)
    add_subdirectory(${tool_dir})
  endif()
endforeach()
