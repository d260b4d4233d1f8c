# CppUTest suites, one executable each, every one a CTest test. Debian's CppUTestConfig.cmake
# computes a wrong prefix, so CppUTest comes from its pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)

add_library(cmpc_test_main STATIC test_main.cpp)
target_link_libraries(cmpc_test_main PUBLIC PkgConfig::CPPUTEST)

# cmpc_add_suite(<name> <sources>...): a CppUTest executable registered with CTest.
function(cmpc_add_suite name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cmpc_test_main cmpc::core cmpc::tools_common)
  add_test(NAME ${name} COMMAND ${name} -c)
endfunction()

foreach(suite_dir core solver sim hal firmware physics vm cross)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${suite_dir}/CMakeLists.txt)
    add_subdirectory(${suite_dir})
  endif()
endforeach()
